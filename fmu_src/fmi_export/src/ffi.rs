//! Pointer handling of the C surface: every argument is checked for NULL before it is read, and
//! an empty array may be NULL.

use crate::status::{FmiError, FmiResult};
use std::ffi::{CStr, c_char};

/// A C array of `n` elements as a slice; NULL is only accepted for an empty array.
///
/// # Safety
/// `ptr` must point to `n` valid elements when it is not NULL.
pub unsafe fn slice<'a, T>(ptr: *const T, n: usize, what: &str) -> FmiResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(FmiError::refused(format!("argument {what} must not be NULL (n = {n})")));
    }
    // SAFETY: non-NULL, and the importer guarantees n elements.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// As [`slice`], for writing.
///
/// # Safety
/// `ptr` must point to `n` writable elements when it is not NULL.
pub unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize, what: &str) -> FmiResult<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(FmiError::refused(format!("argument {what} must not be NULL (n = {n})")));
    }
    // SAFETY: non-NULL, and the importer guarantees n writable elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// A pointer the importer must provide.
pub fn not_null<T>(ptr: *const T, what: &str) -> FmiResult {
    if ptr.is_null() { Err(FmiError::refused(format!("argument {what} must not be NULL"))) } else { Ok(()) }
}

/// Writes through an out-pointer.
///
/// # Safety
/// `ptr` must be writable when it is not NULL.
pub unsafe fn write<T>(ptr: *mut T, value: T, what: &str) -> FmiResult {
    not_null(ptr, what)?;
    // SAFETY: non-NULL and writable by the caller's contract.
    unsafe { ptr.write(value) };
    Ok(())
}

/// The C strings of an array of `n`.
///
/// # Safety
/// `ptr` must point to `n` pointers that are NULL or NUL-terminated strings.
pub unsafe fn strings(ptr: *const *const c_char, n: usize, what: &str) -> FmiResult<Vec<String>> {
    let items = unsafe { slice(ptr, n, what)? };
    items
        .iter()
        .enumerate()
        .map(|(k, &p)| {
            not_null(p, &format!("{what}[{k}]"))?;
            // SAFETY: non-NULL and NUL-terminated by the caller's contract.
            Ok(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
        })
        .collect()
}

/// A C string that may be NULL.
///
/// # Safety
/// `ptr` must be NULL or a NUL-terminated string.
pub unsafe fn optional_string(ptr: *const c_char) -> Option<String> {
    (!ptr.is_null()).then(|| unsafe { CStr::from_ptr(ptr) }.to_string_lossy().into_owned())
}
