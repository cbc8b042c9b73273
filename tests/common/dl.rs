//! A shared library of a peer's harness, opened with `dlopen` and kept loaded for the process
//! (`examples/tick_vs_tsid.rs`, `bench/solvers/driver.rs`).

use std::ffi::{c_void, CStr, CString};

/// An open library.
pub struct Library {
    handle: *mut c_void,
    path: String,
}

impl Library {
    /// Opens `path` (`RTLD_NOW | RTLD_LOCAL`); panics with `dlerror`'s reason if it cannot.
    pub fn open(path: &str) -> Library {
        let c = CString::new(path).expect("a path without NUL");
        // SAFETY: a NUL-terminated path; dlerror's message is read before any other dl call.
        let handle = unsafe { libc::dlopen(c.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
        if handle.is_null() {
            // SAFETY: dlopen failed, so dlerror returns a NUL-terminated message.
            let e = unsafe { CStr::from_ptr(libc::dlerror()) }.to_string_lossy();
            panic!("dlopen {path}: {e}");
        }
        Library {
            handle,
            path: path.to_owned(),
        }
    }

    /// The address of `name`; panics when the library has no such symbol. The caller casts it
    /// to the function type the library exports.
    pub fn symbol(&self, name: &str) -> *mut c_void {
        let cs = CString::new(name).expect("a symbol name without NUL");
        // SAFETY: an open handle and a NUL-terminated name.
        let p = unsafe { libc::dlsym(self.handle, cs.as_ptr()) };
        assert!(!p.is_null(), "{}: no symbol {name}", self.path);
        p
    }
}
