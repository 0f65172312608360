//! Deterministic numbers for controller text: fixed decimals, `.` as separator, no
//! exponents, no negative zero.

/// `value` with `decimals` fixed decimals; a value that rounds to zero is written without a
/// sign (`0.000000`, never `-0.000000`). Callers check finiteness first.
pub fn fixed(value: f64, decimals: usize) -> String {
    let text = format!("{value:.decimals$}");
    if text.starts_with('-') && text[1..].bytes().all(|b| b == b'0' || b == b'.') {
        text[1..].to_owned()
    } else {
        text
    }
}

/// `values` with `decimals` fixed decimals, joined by `", "`.
pub fn list(values: &[f64], decimals: usize) -> String {
    values
        .iter()
        .map(|v| fixed(*v, decimals))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Only printable ASCII survives (other characters become `?`): URScript over port 30002
/// and KRL take nothing else.
pub fn ascii(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_graphic() || c == ' ' {
                c
            } else {
                '?'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negative_zero_loses_its_sign_and_nothing_else_does() {
        assert_eq!(fixed(-0.0, 4), "0.0000");
        assert_eq!(fixed(-0.00004, 4), "0.0000");
        assert_eq!(fixed(-0.00005001, 4), "-0.0001");
        assert_eq!(fixed(1.2345674, 6), "1.234567");
        assert_eq!(fixed(1e-12, 3), "0.000");
        assert_eq!(fixed(123456789.0, 2), "123456789.00");
        assert_eq!(list(&[0.0, -1.0], 1), "0.0, -1.0");
    }

    #[test]
    fn only_printable_ascii_is_kept() {
        assert_eq!(ascii("ρ = 0.5\tä"), "? = 0.5??");
    }
}
