//! The pointer-to-Rust conversions both FMI versions' C functions make on
//! the importer's arguments (the only `unsafe` helpers outside their ffi
//! files), written once.

use std::borrow::Cow;
use std::ffi::CStr;
use std::os::raw::c_char;

/// A slice from an importer's array of `n` elements; a NULL array with
/// `n == 0` is an empty slice. `Err` (the text after the array's name) for
/// NULL with `n > 0`.
///
/// # Safety
/// A non-NULL `ptr` must point to at least `n` valid elements that stay
/// valid and unaliased by writes for the lifetime `'a`.
pub(crate) unsafe fn slice<'a, T>(ptr: *const T, n: usize) -> Result<&'a [T], String> {
    if n == 0 {
        Ok(&[])
    } else if ptr.is_null() {
        Err(format!("is NULL but {n} elements were announced"))
    } else {
        // SAFETY: non-NULL, and by this function's contract valid for `n`
        // elements during `'a`.
        Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
    }
}

/// Like [`slice`], for an array the FMU writes.
///
/// # Safety
/// A non-NULL `ptr` must point to at least `n` writable elements, not
/// otherwise accessed during `'a`.
pub(crate) unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize) -> Result<&'a mut [T], String> {
    if n == 0 {
        Ok(&mut [])
    } else if ptr.is_null() {
        Err(format!("is NULL but {n} elements were announced"))
    } else {
        // SAFETY: non-NULL, and by this function's contract writable for `n`
        // elements during `'a` with no other access.
        Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
    }
}

/// Whether the arrays `a[..n]` and `b[..m]` share any byte (address
/// arithmetic only; nothing is dereferenced).
pub(crate) fn overlap<T>(a: *const T, n: usize, b: *const T, m: usize) -> bool {
    let size = std::mem::size_of::<T>();
    let (a0, b0) = (a as usize, b as usize);
    let a1 = a0.saturating_add(n.saturating_mul(size));
    let b1 = b0.saturating_add(m.saturating_mul(size));
    n > 0 && m > 0 && !a.is_null() && !b.is_null() && a0 < b1 && b0 < a1
}

/// A Rust string from a C string; NULL is `None`.
///
/// # Safety
/// A non-NULL `s` must be a NUL-terminated string valid during `'a`.
pub(crate) unsafe fn c_str<'a>(s: *const c_char) -> Option<Cow<'a, str>> {
    if s.is_null() {
        None
    } else {
        // SAFETY: non-NULL and NUL-terminated by this function's contract.
        Some(unsafe { CStr::from_ptr(s) }.to_string_lossy())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlap_is_about_shared_elements() {
        let a = [0.0f64; 4];
        let p = a.as_ptr();
        assert!(overlap(p, 2, p.wrapping_add(1), 2));
        assert!(!overlap(p, 2, p.wrapping_add(2), 2));
        // Adjacent the other way round: b ends where a begins.
        assert!(!overlap(p.wrapping_add(2), 2, p, 2));
        assert!(overlap(p.wrapping_add(1), 2, p, 2));
        assert!(!overlap(p, 0, p, 2));
        assert!(!overlap(std::ptr::null(), 2, p, 2));
        // An empty array shares nothing, even at an address inside the other.
        assert!(!overlap(p.wrapping_add(1), 0, p, 4));
        assert!(!overlap(p, 4, p.wrapping_add(1), 0));
    }
}
