//! The mutated-spec corpus shared by the fuzz tests (`compiler/tests/fuzz.rs`, and the root
//! package's `tests/dry_tick.rs`): example specs as seeds, and mutations aimed at the names the
//! compiler resolves and the sizes it lays out.
#![allow(dead_code)]

use proptest::prelude::*;

pub const SEEDS: &[&str] = &[
    include_str!("../../../examples/talos_balance.toml"),
    include_str!("../../../examples/talos_four_forces.toml"),
    include_str!("../../../examples/talos_exact_cone.toml"),
    include_str!("../../../examples/talos_walk.toml"),
    include_str!("../../../examples/talos_hand_support.toml"),
    include_str!("../../../examples/talos_thermal.toml"),
    include_str!("../../../examples/g1_balance.toml"),
    include_str!("../../../examples/g1_four_forces.toml"),
    include_str!("../../../examples/g1_walk.toml"),
    include_str!("../../../examples/talos_squat_pads.toml"),
];

/// Replacement values aimed at the names the compiler resolves and the sizes it lays out.
pub const WORDS: &[&str] = &[
    "left_sole_link",
    "right_sole_link",
    "left_sole_lnk",
    "torso_2_link",
    "base_link",
    "gripper_right_base_link",
    "leg_left_6_link",
    "left_ankle_roll_link",
    "*",
    "leg_*",
    "leg_*_9_joint",
    "arm_*",
    "head_*",
    "*_knee_joint",
    "",
    "exact",
    "pyramid",
    "point",
    "four_forces",
    "wrench_cone",
    "dense",
    "clarabel",
    "frame",
    "posture",
    "orientation",
    "angular_momentum",
    "rpy",
    "x",
    "neutral",
    "initial",
    "com / posture / torso",
    "posture / com",
    "../nowhere.urdf",
    "talos_balance.toml",
];

pub const LINES: &[&str] = &[
    "floating_base = false",
    "controlled_joints = [\"leg_*\", \"torso_*\"]",
    "controlled_joints = \"arm_*\"",
    "between = [\"leg_right_3_link\", \"leg_right_4_link\"]",
    "between = [\"leg_left_6_link\", \"left_sole_link\"]",
    "cone = \"exact\"",
    "solver.backend = \"dense\"",
    "normal = [0.0, 0.6, 0.8]",
    "corners = [[0.1, 0.05, 0.0], [-0.1, 0.05, 0.0], [-0.1, -0.05, 0.0], [0.1, -0.06, 0.0]]",
    "corners = [[0.1, 0.05, 0.0], [-0.1, 0.05, 0.01], [-0.1, -0.05, 0.0]]",
    "torque = { \"leg_*\" = 10.0, \"nope\" = 1.0 }",
    "joints = [\"leg_left_*\"]",
    "reference.position = [0.0, 0.0, 1.0]",
    "reference.rpy = [0.1, 0.2, 0.3]",
    "mask = \"xz\"",
    "active = false",
    "model = \"point\"",
    "[[task]]\nname = \"extra\"\nkind = \"frame\"\nframe = \"torso_2_link\"\nkp = 1.0",
    "[[contact]]\nname = \"hand\"\nframe = \"gripper_left_base_link\"\nmodel = \"point\"\nmu = 0.4",
    "[limits]\nposition = false\nvelocity = false",
    "[controller]\nformulation = \"nullspace\"",
    "formulation = \"nullspace\"",
];

#[derive(Clone, Debug)]
pub enum Mutation {
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    ReplaceString(usize, usize),
    ReplaceNumber(usize, usize),
    InsertLine(usize, usize),
    ReplaceByte(usize, u8),
    Truncate(usize),
}

pub fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(Mutation::DeleteLine),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        (any::<usize>(), 0..WORDS.len()).prop_map(|(a, b)| Mutation::ReplaceString(a, b)),
        (any::<usize>(), 0..6usize).prop_map(|(a, b)| Mutation::ReplaceNumber(a, b)),
        (any::<usize>(), 0..LINES.len()).prop_map(|(a, b)| Mutation::InsertLine(a, b)),
        (any::<usize>(), 32u8..127).prop_map(|(a, b)| Mutation::ReplaceByte(a, b)),
        any::<usize>().prop_map(Mutation::Truncate),
    ]
}

fn floor(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

pub fn apply(src: &str, m: &Mutation) -> String {
    let mut lines: Vec<String> = src.lines().map(str::to_string).collect();
    let n = lines.len().max(1);
    let joined = |l: Vec<String>| l.join("\n") + "\n";
    match *m {
        Mutation::DeleteLine(i) if !lines.is_empty() => {
            lines.remove(i % n);
            joined(lines)
        }
        Mutation::DuplicateLine(i) if !lines.is_empty() => {
            let l = lines[i % n].clone();
            lines.insert(i % n, l);
            joined(lines)
        }
        Mutation::SwapLines(a, b) if !lines.is_empty() => {
            lines.swap(a % n, b % n);
            joined(lines)
        }
        Mutation::InsertLine(a, k) => {
            lines.insert(a % (lines.len() + 1), LINES[k].to_string());
            joined(lines)
        }
        Mutation::ReplaceString(k, w) => {
            let quotes: Vec<usize> = src.match_indices('"').map(|(i, _)| i).collect();
            let pairs: Vec<(usize, usize)> = quotes
                .chunks(2)
                .filter(|c| c.len() == 2)
                .map(|c| (c[0] + 1, c[1]))
                .filter(|(a, b)| !src[*a..*b].contains('\n'))
                .collect();
            if pairs.is_empty() {
                return src.to_string();
            }
            let (a, b) = pairs[k % pairs.len()];
            format!("{}{}{}", &src[..a], WORDS[w], &src[b..])
        }
        Mutation::ReplaceNumber(k, v) => {
            let nums: Vec<(usize, usize)> = src
                .match_indices(|c: char| c.is_ascii_digit())
                .map(|(i, _)| i)
                .filter(|&i| i == 0 || !src.as_bytes()[i - 1].is_ascii_alphanumeric())
                .map(|i| {
                    let e = src[i..]
                        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                        .map_or(src.len(), |e| i + e);
                    (i, e)
                })
                .collect();
            if nums.is_empty() {
                return src.to_string();
            }
            let (a, b) = nums[k % nums.len()];
            let val = ["0", "0.0001", "1e6", "3", "100", "0.5"][v];
            format!("{}{}{}", &src[..a], val, &src[b..])
        }
        Mutation::ReplaceByte(i, c) => {
            let i = floor(src, i % (src.len() + 1));
            let end = src[i..].chars().next().map_or(i, |ch| i + ch.len_utf8());
            format!("{}{}{}", &src[..i], c as char, &src[end..])
        }
        Mutation::Truncate(i) => src[..floor(src, i % (src.len() + 1))].to_string(),
        _ => src.to_string(),
    }
}

/// The seeded strategy: a seed spec and 1 to 3 mutations.
pub fn strategy() -> impl Strategy<Value = (usize, Vec<Mutation>)> {
    (0..SEEDS.len(), prop::collection::vec(mutation(), 1..4))
}

/// The spec text of a case.
pub fn spec((seed, muts): &(usize, Vec<Mutation>)) -> String {
    let mut src = SEEDS[*seed].to_string();
    for m in muts {
        src = apply(&src, m);
    }
    src
}
