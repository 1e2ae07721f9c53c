//! Argument reading shared by the controller and plant bindings: one reader of a sequence of
//! N values ([`seq_of`]), the check for containers whose order is arbitrary ([`unordered`]),
//! and the one-line message helpers ([`shortened`], [`nearest`]).

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyBytes, PyDict, PyFloat, PyFrozenSet, PyInt, PyList, PyMemoryView, PySet, PyString, PyTuple};

pub(super) fn err(msg: String) -> PyErr {
    PyValueError::new_err(msg)
}

/// `repr(obj)` for a message, cut to 80 characters (a broken `__repr__` gives a placeholder).
pub(super) fn repr(obj: &Bound<'_, PyAny>) -> String {
    shortened(obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "<unrepresentable>".into()))
}

/// A repr for a message, cut to 80 characters: it names the value, it need not spell out
/// 10**200.
pub(super) fn shortened(r: String) -> String {
    match r.char_indices().nth(80) {
        Some((i, _)) => format!("{}…", &r[..i]),
        None => r,
    }
}

/// `e` is the user's value being the wrong kind (TypeError or ValueError from a conversion),
/// as opposed to KeyboardInterrupt, MemoryError or the like, which must reach the caller as
/// they are.
pub(super) fn wrong_kind(py: Python<'_>, e: &PyErr) -> bool {
    e.is_instance_of::<PyTypeError>(py) || e.is_instance_of::<PyValueError>(py)
}

/// Map a wrong-kind conversion error to `msg()`; pass any other exception through.
pub(super) fn or_msg(py: Python<'_>, e: PyErr, msg: impl FnOnce() -> String) -> PyErr {
    if wrong_kind(py, &e) {
        err(msg())
    } else {
        e
    }
}

/// A set, a frozenset, a dict or a string: iterable, but not a sequence of values in the
/// caller's order (docs/controller.md §8), so refused wherever a sequence is expected.
pub(super) fn unordered(obj: &Bound<'_, PyAny>) -> bool {
    obj.is_instance_of::<PySet>() || obj.is_instance_of::<PyFrozenSet>() || obj.is_instance_of::<PyDict>() || obj.is_instance_of::<PyString>()
}

/// bytes, bytearray or memoryview: integers 0..255 to Python, read as a sequence only where
/// its values are integers (gain and hand-controller bytes); as forces or angles, a slip.
pub(super) fn byte_string(obj: &Bound<'_, PyAny>) -> bool {
    obj.is_instance_of::<PyBytes>() || obj.is_instance_of::<PyByteArray>() || obj.is_instance_of::<PyMemoryView>()
}

/// Is `item` numpy's `masked` (what iterating a masked array gives at a masked element)?
/// Converted, it is NaN with numpy's "converting a masked element to nan" warning, or the
/// value hidden under the mask; refused by name instead, as the batch calls refuse a masked
/// count. Exact ints and floats are no such thing and skip the look-up; numpy is looked up
/// once, only for another kind of item.
pub(crate) fn is_masked(item: &Bound<'_, PyAny>) -> bool {
    if item.is_exact_instance_of::<PyFloat>() || item.is_exact_instance_of::<PyInt>() {
        return false;
    }
    static MA: pyo3::sync::PyOnceLock<(Py<PyAny>, Py<PyAny>)> = pyo3::sync::PyOnceLock::new();
    let py = item.py();
    let Ok((masked, array)) = MA.get_or_try_init(py, || -> PyResult<_> {
        let ma = py.import("numpy.ma")?;
        Ok((ma.getattr("masked")?.unbind(), ma.getattr("MaskedArray")?.unbind()))
    }) else {
        return false; // no numpy: nothing is masked
    };
    if item.is(masked.bind(py)) {
        return true;
    }
    // a 0-d masked array (np.ma.array(4000, mask=True), masked_invalid(nan)) hides its value too
    item.is_instance(array.bind(py)).unwrap_or(false)
        && item.getattr("ndim").and_then(|n| n.extract::<usize>()).map(|n| n == 0).unwrap_or(false)
        && item.getattr("mask").and_then(|m| m.is_truthy()).unwrap_or(false)
}

/// What the values of a sequence are: integers (bytes welcome) or numbers (bytes refused).
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Values {
    Integers,
    Numbers,
}

/// A sequence of exactly N values, each through `conv` (named `name[i]`): tuples and lists on
/// a fast path; sets, dicts and strings refused (and bytes unless the values are
/// integers); a masked element (numpy's `masked`) refused by name; a memoryview only 1-D; a
/// sized object's length checked first; an iterator read for at most N + 1 items.
#[inline(always)]
pub(super) fn seq_of<T: Copy + Default, const N: usize>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    what: Values,
    conv: impl Fn(&Bound<'_, PyAny>, &dyn Fn() -> String) -> PyResult<T>,
) -> PyResult<[T; N]> {
    let mut out = [T::default(); N];
    let kind = if what == Values::Integers { "integers" } else { "numbers" };
    // each item through `conv`, a masked one refused first, as "= masked is not an integer"
    let conv = |item: &Bound<'_, PyAny>, i: usize| -> PyResult<T> {
        if is_masked(item) {
            let a = if what == Values::Integers { "an integer" } else { "a number" };
            return Err(err(format!("{name}[{i}] = masked is not {a}")));
        }
        conv(item, &|| format!("{name}[{i}]"))
    };
    let check_len = |n: usize| -> PyResult<()> {
        if n != N {
            Err(err(format!("{name} must have {N} values, got {n}")))
        } else {
            Ok(())
        }
    };
    if let Ok(t) = obj.cast::<PyTuple>() {
        check_len(t.len())?;
        for (i, item) in t.iter().enumerate() {
            out[i] = conv(&item, i)?;
        }
    } else if let Ok(l) = obj.cast::<PyList>() {
        check_len(l.len())?;
        for (i, item) in l.iter().enumerate() {
            out[i] = conv(&item, i)?;
        }
    } else {
        let py = obj.py();
        let msg = || format!("{name} must be a sequence of {N} {kind}, got {}", repr(obj));
        if unordered(obj) || (what == Values::Numbers && byte_string(obj)) {
            return Err(err(msg()));
        }
        if let Ok(m) = obj.cast::<PyMemoryView>() {
            // iterating a 2-D memoryview raises NotImplementedError
            let ndim: usize = m.getattr("ndim")?.extract()?;
            if ndim != 1 {
                return Err(err(format!("{name} must be a sequence of {N} {kind}, got a {ndim}-D memoryview")));
            }
        }
        // a sized object (a numpy array, a range) says its length: the message gives it
        match obj.len() {
            Ok(n) => check_len(n)?,
            Err(e) if wrong_kind(py, &e) => {}
            Err(e) => return Err(e),
        }
        let iter = obj.try_iter().map_err(|e| or_msg(py, e, msg))?;
        // at most N + 1 items: enough to tell a wrong length, and an endless iterator ends
        let items: Vec<Bound<'_, PyAny>> = iter.take(N + 1).collect::<PyResult<_>>().map_err(|e| or_msg(py, e, msg))?;
        if items.len() > N {
            return Err(err(format!("{name} must have {N} values, got more")));
        }
        check_len(items.len())?;
        for (i, item) in items.iter().enumerate() {
            out[i] = conv(item, i)?;
        }
    }
    Ok(out)
}

/// Levenshtein distance, by characters.
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// The known name closest to `key` (edit distance at most 2 and under half its length; the
/// first such in `known`'s order on a tie), for a "did you mean" hint. The reference's
/// `state._nearest` is the same rule.
pub(super) fn nearest<'a>(key: &str, known: &[&'a str]) -> Option<&'a str> {
    let n = key.chars().count();
    let mut best: Option<(usize, &'a str)> = None;
    for &k in known {
        let d = distance(key, k);
        if d <= 2 && 2 * d < n.max(k.chars().count()) && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, k));
        }
    }
    best.map(|(_, k)| k)
}

/// ValueError for the first key of `d` not in `known`, named `{name} has an unknown entry
/// 'key'` (the key's repr, cut as [`repr`] cuts one) with a "did you mean" hint; keys are
/// compared as the strings they are (a non-string key is always unknown).
pub(super) fn no_unknown_keys(d: &Bound<'_, PyDict>, name: &str, known: &[&str]) -> PyResult<()> {
    for k in d.keys() {
        let s: Option<String> = k.extract().ok();
        if s.as_deref().is_some_and(|s| known.contains(&s)) {
            continue;
        }
        // Python's repr, as the reference shows a key: one line whatever the key holds
        let hint = s.as_deref().and_then(|s| nearest(s, known));
        let hint = hint.map(|n| format!(" (did you mean {}?)", repr(PyString::new(d.py(), n).as_any()))).unwrap_or_default();
        return Err(err(format!("{name} has an unknown entry {}{hint}", repr(&k))));
    }
    Ok(())
}
