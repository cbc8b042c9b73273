//! A controller's message buffer: fixed capacity, written through `fmt::Write` without
//! allocating, so that a failing tick can say why from inside the step call.

use std::ffi::c_char;
use std::fmt::{Display, Write};

/// Capacity in bytes, the terminating NUL included.
const CAPACITY: usize = 1024;

/// A NUL-terminated UTF-8 message, truncated to [`CAPACITY`].
pub struct Message {
    buf: [u8; CAPACITY],
    len: usize,
}

/// The longest prefix of `text` of at most `max` bytes that ends on a character boundary.
pub fn truncated(text: &str, max: usize) -> usize {
    if text.len() <= max {
        return text.len();
    }
    (0..=max)
        .rev()
        .find(|&i| text.is_char_boundary(i))
        .unwrap_or(0)
}

impl Message {
    /// An empty message.
    pub fn new() -> Message {
        Message {
            buf: [0; CAPACITY],
            len: 0,
        }
    }

    /// Empties the message.
    pub fn clear(&mut self) {
        self.len = 0;
        self.buf[0] = 0;
    }

    /// Replaces the message with `e`'s text.
    pub fn set(&mut self, e: &dyn Display) {
        self.clear();
        let _ = write!(self, "{e}");
        self.buf[self.len] = 0;
    }

    /// The NUL-terminated text.
    pub fn as_ptr(&self) -> *const c_char {
        self.buf.as_ptr().cast()
    }
}

impl Write for Message {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let room = CAPACITY - 1 - self.len;
        let n = truncated(s, room);
        self.buf[self.len..self.len + n].copy_from_slice(&s.as_bytes()[..n]);
        self.len += n;
        Ok(())
    }
}
