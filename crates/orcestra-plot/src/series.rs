//! Data ranges of the panels and thinning of long series.

/// The low-to-high range that holds every value in `values` and every finite value in
/// `extra` (limits), with a margin of `pad` (a fraction of the span) on both sides.
/// A range that would be empty is widened to `min_span`.
pub(crate) fn padded_range(
    values: impl IntoIterator<Item = f64>,
    extra: &[f64],
    pad: f64,
    min_span: f64,
) -> (f64, f64) {
    let mut low = f64::INFINITY;
    let mut high = f64::NEG_INFINITY;
    for value in values
        .into_iter()
        .chain(extra.iter().copied())
        .filter(|value| value.is_finite())
    {
        low = low.min(value);
        high = high.max(value);
    }
    if low > high {
        return (-min_span / 2.0, min_span / 2.0);
    }
    let span = high - low;
    if span < min_span {
        let centre = 0.5 * (low + high);
        return (centre - min_span / 2.0, centre + min_span / 2.0);
    }
    (low - pad * span, high + pad * span)
}

/// The time range of the panels; a single sample gets one second around it.
pub(crate) fn time_range(times_s: &[f64]) -> (f64, f64) {
    match (times_s.first(), times_s.last()) {
        (Some(&first), Some(&last)) if last > first => (first, last),
        (Some(&first), _) => (first - 0.5, first + 0.5),
        _ => (0.0, 1.0),
    }
}

/// Ranges around `x` and `y` bounds with the same metres per pixel on both axes, for a plotting
/// area of `columns` × `rows` pixel steps (one less than its size in pixels).
pub(crate) fn equal_scale_ranges(
    x: (f64, f64),
    y: (f64, f64),
    columns: i32,
    rows: i32,
) -> ((f64, f64), (f64, f64)) {
    let columns = f64::from(columns.max(1));
    let rows = f64::from(rows.max(1));
    let metres_per_pixel = ((x.1 - x.0) / columns).max((y.1 - y.0) / rows);
    let half_width = 0.5 * metres_per_pixel * columns;
    let half_height = 0.5 * metres_per_pixel * rows;
    let centre_x = 0.5 * (x.0 + x.1);
    let centre_y = 0.5 * (y.0 + y.1);
    (
        (centre_x - half_width, centre_x + half_width),
        (centre_y - half_height, centre_y + half_height),
    )
}

/// The (time, value) points to draw for a series on a plot `columns` pixels wide.
///
/// Short series come back whole. A series with more than four samples per pixel column keeps,
/// per column, its first, lowest, highest and last sample in time order, so the drawn envelope
/// is the same and the image (above all the SVG) stays small.
pub(crate) fn thinned(times_s: &[f64], values: &[f64], columns: usize) -> Vec<(f64, f64)> {
    let samples = times_s.len().min(values.len());
    let columns = columns.max(1);
    if samples <= 4 * columns {
        return (0..samples).map(|i| (times_s[i], values[i])).collect();
    }
    let (start, end) = time_range(times_s);
    let bucket_of = |t: f64| {
        let fraction = (t - start) / (end - start);
        ((fraction * columns as f64) as usize).min(columns - 1)
    };
    let mut kept = Vec::with_capacity(4 * columns);
    let mut index = 0;
    while index < samples {
        let bucket = bucket_of(times_s[index]);
        let first = index;
        let (mut lowest, mut highest) = (index, index);
        while index < samples && bucket_of(times_s[index]) == bucket {
            if values[index] < values[lowest] {
                lowest = index;
            }
            if values[index] > values[highest] {
                highest = index;
            }
            index += 1;
        }
        let mut picks = [first, lowest, highest, index - 1];
        picks.sort_unstable();
        let mut previous = None;
        for pick in picks {
            if previous != Some(pick) {
                kept.push((times_s[pick], values[pick]));
                previous = Some(pick);
            }
        }
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padded_range_holds_values_and_finite_limits() {
        let (low, high) = padded_range([0.0, 1.0], &[-2.0, f64::INFINITY], 0.05, 0.1);
        assert!(low < -2.0 && high > 1.0 && high < 1.2, "{low} {high}");
        assert_eq!(padded_range([3.0], &[], 0.05, 1.0), (2.5, 3.5));
    }

    #[test]
    fn equal_scale_has_the_same_metres_per_pixel() {
        let (x, y) = equal_scale_ranges((0.0, 1.0), (0.0, 0.2), 400, 300);
        let along_x = (x.1 - x.0) / 400.0;
        let along_y = (y.1 - y.0) / 300.0;
        assert!((along_x - along_y).abs() < 1e-12);
        assert!(x.0 <= 0.0 && x.1 >= 1.0 && y.0 <= 0.0 && y.1 >= 0.2);
    }

    #[test]
    fn thinning_keeps_the_envelope() {
        let times: Vec<f64> = (0..10_000).map(|i| f64::from(i) * 1e-3).collect();
        let values: Vec<f64> = times.iter().map(|t| (40.0 * t).sin()).collect();
        let kept = thinned(&times, &values, 100);
        assert!(kept.len() <= 400 && kept.len() > 200, "{}", kept.len());
        let peak = kept.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        assert!(peak > 0.999, "{peak}");
        assert!(kept.windows(2).all(|w| w[0].0 <= w[1].0));
        assert_eq!(kept.first(), Some(&(0.0, 0.0)));
    }
}
