//! Parsing of comma-separated numeric arguments, strict about count and finiteness.

use anyhow::{Context, Result, bail};

/// Parses `a,b,c` into finite numbers.
pub fn numbers(text: &str) -> Result<Vec<f64>> {
    let trimmed = text.trim();
    if trimmed.is_empty() {
        return Ok(Vec::new());
    }
    trimmed
        .split(',')
        .enumerate()
        .map(|(i, part)| {
            let value: f64 = part
                .trim()
                .parse()
                .with_context(|| format!("value {} (`{}`) is not a number", i + 1, part.trim()))?;
            if !value.is_finite() {
                bail!("value {} (`{}`) is not finite", i + 1, part.trim());
            }
            Ok(value)
        })
        .collect()
}

/// Parses exactly `N` comma-separated finite numbers.
pub fn fixed<const N: usize>(text: &str, what: &str) -> Result<[f64; N]> {
    let values = numbers(text).with_context(|| format!("--{what}"))?;
    values.try_into().map_err(|v: Vec<f64>| {
        anyhow::anyhow!(
            "--{what} needs {N} comma-separated numbers, got {}",
            v.len()
        )
    })
}

/// Parses `x,y,z;x,y,z;...` into points.
pub fn points3(text: &str, what: &str) -> Result<Vec<[f64; 3]>> {
    text.split(';')
        .filter(|s| !s.trim().is_empty())
        .enumerate()
        .map(|(i, p)| fixed::<3>(p, what).with_context(|| format!("waypoint {}", i + 1)))
        .collect()
}
