//! C arrays as Rust slices, for the bindings of both standards: a null pointer with a
//! non-zero count, or a count that cannot describe a real array, gives None instead of a slice.

/// Whether `n` elements of `T` can form a slice (at most isize::MAX bytes): a larger nvr or
/// size cannot describe a real array and is refused before any slice is formed.
pub fn fits<T>(n: usize) -> bool {
    n <= isize::MAX as usize / std::mem::size_of::<T>().max(1)
}

/// A slice from a C array, or None if the pointer is null while n > 0.
///
/// # Safety
/// A non-null `p` points to `n` initialized elements that outlive `'a` and are not written.
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    match (n, p.is_null() || !fits::<T>(n)) {
        (0, _) => Some(&[]),
        (_, true) => None,
        // SAFETY: non-null with n elements (at most isize::MAX bytes), by the caller's contract.
        _ => Some(unsafe { std::slice::from_raw_parts(p, n) }),
    }
}

/// A writable slice from a C array, or None if the pointer is null while n > 0.
///
/// # Safety
/// A non-null `p` points to `n` elements writable for `'a` and not aliased.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    match (n, p.is_null() || !fits::<T>(n)) {
        (0, _) => Some(&mut []),
        (_, true) => None,
        // SAFETY: non-null with n writable elements (at most isize::MAX bytes), by the caller's
        // contract.
        _ => Some(unsafe { std::slice::from_raw_parts_mut(p, n) }),
    }
}
