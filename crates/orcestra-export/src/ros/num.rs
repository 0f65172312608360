//! Deterministic numbers, times and names for the ROS 2 writers.

use super::RosError;

/// Nanoseconds per second.
const NANOS_PER_SEC: u32 = 1_000_000_000;

/// A finite float as ROS YAML text: fixed 9 decimals, trailing zeros trimmed but at least one
/// decimal (`0.0`, `-1.570796327`), never `-0.0`, never an exponent. The caller checks
/// finiteness; a non-finite value (never written) gives `.nan`/`.inf` text here.
pub fn format_float(value: f64) -> String {
    if !value.is_finite() {
        return if value.is_nan() { ".nan" } else { ".inf" }.to_string();
    }
    let mut text = format!("{value:.9}");
    while text.ends_with('0') && !text.ends_with(".0") {
        text.pop();
    }
    if text == "-0.0" {
        text.remove(0);
    }
    text
}

/// `seconds` as ROS `{sec, nanosec}`: nanoseconds rounded, a rounding to 1e9 carried into
/// `sec`. `None` for NaN, infinite, negative or beyond `int32` seconds.
pub fn split_time(seconds: f64) -> Option<(i32, u32)> {
    if !seconds.is_finite() || seconds < 0.0 || seconds >= f64::from(i32::MAX) + 1.0 {
        return None;
    }
    let whole = seconds.floor();
    let nanos = ((seconds - whole) * f64::from(NANOS_PER_SEC)).round();
    // `whole` is in 0..=i32::MAX and `nanos` in 0..=1e9, so the casts are exact.
    let (mut sec, mut nanosec) = (whole as i64, nanos as u32);
    if nanosec >= NANOS_PER_SEC {
        sec += 1;
        nanosec -= NANOS_PER_SEC;
    }
    Some((i32::try_from(sec).ok()?, nanosec))
}

/// Total nanoseconds of a split time, for ordering.
pub fn total_nanos((sec, nanosec): (i32, u32)) -> i64 {
    i64::from(sec) * i64::from(NANOS_PER_SEC) + i64::from(nanosec)
}

/// A string as a YAML flow scalar: plain when it is an identifier (a letter, `_` or `/`, then
/// also digits, `.` and `-`) that YAML 1.1 does not read as a bool or null, otherwise
/// single-quoted. Control characters are refused.
pub fn yaml_string(what: &'static str, text: &str) -> Result<String, RosError> {
    if text.chars().any(char::is_control) {
        return Err(RosError::BadName {
            what,
            name: text.to_string(),
        });
    }
    const RESERVED: [&str; 12] = [
        "y", "n", "yes", "no", "on", "off", "true", "false", "null", "nan", "inf", "~",
    ];
    let plain = text
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_' || c == '/')
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '/' | '.' | '-'))
        && !RESERVED.contains(&text.to_ascii_lowercase().as_str());
    Ok(if plain {
        text.to_string()
    } else {
        format!("'{}'", text.replace('\'', "''"))
    })
}

/// Comment text as `# ` lines (one per line of every entry; an empty entry gives `#`).
pub fn comment_lines(out: &mut String, comments: &[String]) {
    for comment in comments {
        for line in comment.split('\n') {
            push_comment(out, line.trim_end_matches('\r'));
        }
    }
}

/// One `# text` line (`#` alone for empty text).
pub fn push_comment(out: &mut String, text: &str) {
    if text.is_empty() {
        out.push_str("#\n");
    } else {
        out.push_str("# ");
        out.push_str(text);
        out.push('\n');
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_are_fixed_trimmed_and_never_negative_zero() {
        assert_eq!(format_float(0.0), "0.0");
        assert_eq!(format_float(-0.0), "0.0");
        assert_eq!(format_float(-1e-12), "0.0");
        assert_eq!(format_float(-std::f64::consts::FRAC_PI_2), "-1.570796327");
        assert_eq!(format_float(1e21), "1000000000000000000000.0");
        assert_eq!(format_float(2.5), "2.5");
        assert_eq!(format_float(1e-9), "0.000000001");
    }

    #[test]
    fn times_round_and_carry() {
        assert_eq!(split_time(1.6), Some((1, 600_000_000)));
        assert_eq!(split_time(0.999_999_999_9), Some((1, 0)));
        assert_eq!(split_time(-0.1), None);
        assert_eq!(split_time(f64::NAN), None);
        assert_eq!(split_time(3e9), None);
    }

    #[test]
    fn names_are_quoted_when_yaml_would_misread_them() {
        assert_eq!(yaml_string("joint", "joint_1").unwrap(), "joint_1");
        assert_eq!(yaml_string("joint", "yes").unwrap(), "'yes'");
        assert_eq!(yaml_string("joint", "1a").unwrap(), "'1a'");
        assert_eq!(yaml_string("joint", "it's").unwrap(), "'it''s'");
        assert_eq!(yaml_string("frame", "").unwrap(), "''");
        assert_eq!(yaml_string("file", "x_0.mcap").unwrap(), "x_0.mcap");
        assert_eq!(yaml_string("file", "my bag").unwrap(), "'my bag'");
        assert!(yaml_string("joint", "a\nb").is_err());
    }
}
