//! What the bench binaries share: their environment-variable modes.

/// The count in environment variable `name`: `None` when it is unset; a panic naming it when
/// it is not a whole number ≥ `min` (`2e7`, `20_000_000`), so a mistyped mode is not
/// silently replaced by criterion's own run (and a per-cycle time of 0 ns).
pub fn env_count(name: &str, min: usize) -> Option<usize> {
    let v = std::env::var(name).ok()?;
    match v.trim().parse::<usize>() {
        Ok(n) if n >= min => Some(n),
        _ => panic!("{name} must be a whole number ≥ {min} (digits only), got {v:?}"),
    }
}
