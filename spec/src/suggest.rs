//! Did-you-mean suggestions by edit distance.

/// Optimal-string-alignment edit distance (insertions, deletions, substitutions and adjacent
/// transpositions each cost 1), compared case-insensitively, on characters.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().flat_map(char::to_lowercase).collect();
    let b: Vec<char> = b.chars().flat_map(char::to_lowercase).collect();
    let (n, m) = (a.len(), b.len());
    if n == 0 || m == 0 {
        return n.max(m);
    }
    // Three rolling rows: i-2, i-1, i.
    let mut prev2 = vec![0usize; m + 1];
    let mut prev: Vec<usize> = (0..=m).collect();
    let mut cur = vec![0usize; m + 1];
    for i in 1..=n {
        cur[0] = i;
        for j in 1..=m {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut d = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d = d.min(prev2[j - 2] + 1);
            }
            cur[j] = d;
        }
        std::mem::swap(&mut prev2, &mut prev);
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[m]
}

/// The candidate closest to `name`, if it is close enough to be a plausible typo.
///
/// A candidate qualifies when its edit distance is at most a third of the longer name (at
/// least 1), or when one name is a case-insensitive prefix of the other and the shorter has at
/// least 3 characters. Ties keep the first candidate given.
pub fn did_you_mean<'a, I, S>(name: &str, candidates: I) -> Option<&'a str>
where
    I: IntoIterator<Item = &'a S>,
    S: AsRef<str> + ?Sized + 'a,
{
    let lname = name.to_lowercase();
    let mut best: Option<(usize, &'a str)> = None;
    for c in candidates {
        let c = c.as_ref();
        if c == name {
            continue;
        }
        let d = edit_distance(name, c);
        let longest = name.chars().count().max(c.chars().count());
        let limit = (longest / 3).max(1);
        let lc = c.to_lowercase();
        let prefix = (lc.starts_with(&lname) && lname.chars().count() >= 3)
            || (lname.starts_with(&lc) && lc.chars().count() >= 3);
        if d <= limit || prefix {
            // Prefix matches rank after close typos of the same distance.
            let score = if d <= limit { d * 2 } else { d * 2 + 1 };
            if best.is_none_or(|(b, _)| score < b) {
                best = Some((score, c));
            }
        }
    }
    best.map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("weight", "wieght"), 1);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("MU", "mu"), 0);
    }

    #[test]
    fn suggestions() {
        let keys = ["name", "frame", "model", "mu", "half_size", "fmin", "fmax"];
        assert_eq!(did_you_mean("fram", &keys), Some("frame"));
        assert_eq!(did_you_mean("halfsize", &keys), Some("half_size"));
        assert_eq!(did_you_mean("f_max", &keys), Some("fmax"));
        assert_eq!(did_you_mean("banana", &keys), None);
        let owned = vec![String::from("torso"), String::from("posture")];
        assert_eq!(did_you_mean("torsoo", &owned), Some("torso"));
    }
}
