//! End-to-end checks of the drawn images: the pixels are where the layout says.

use std::collections::HashSet;
use std::f64::consts::PI;
use std::path::Path;

use orcestra_plot::{
    BasePath, CURVE_COLOUR, JointKind, JointSeries, LIMIT_COLOUR, Panel, PanelKind, Plot,
    PlotError, PlotFormat, PlotInput, ROUTE_COLOUR, Rgb, SCALED_LIMIT_COLOUR, TcpPath,
    WAYPOINT_COLOUR, plot,
};

const SAMPLES: usize = 401;
const DURATION_S: f64 = 4.0;

/// Six joints moving as sinusoids well inside their limits; joint 5 is continuous, joint 2
/// prismatic; joints 0..=3 know their acceleration limit.
fn arm_input() -> PlotInput {
    let times_s: Vec<f64> = (0..SAMPLES)
        .map(|i| DURATION_S * i as f64 / (SAMPLES - 1) as f64)
        .collect();
    let joints = (0..6)
        .map(|j| {
            let amplitude = 0.4 + 0.1 * j as f64;
            let omega = 2.0 * PI / DURATION_S * (1.0 + (j % 3) as f64);
            let phase = 0.3 * j as f64;
            let offset = 0.2 * j as f64 - 0.5;
            let at = |f: &dyn Fn(f64) -> f64| times_s.iter().map(|&t| f(t)).collect::<Vec<_>>();
            let peak_speed = amplitude * omega;
            JointSeries {
                name: format!("joint_{}", j + 1),
                kind: if j == 2 {
                    JointKind::Prismatic
                } else {
                    JointKind::Revolute
                },
                positions: at(&|t| offset + amplitude * (omega * t + phase).sin()),
                velocities: at(&|t| amplitude * omega * (omega * t + phase).cos()),
                accelerations: at(&|t| -amplitude * omega * omega * (omega * t + phase).sin()),
                lower: if j == 5 {
                    f64::NEG_INFINITY
                } else {
                    offset - 1.5 * amplitude
                },
                upper: if j == 5 {
                    f64::INFINITY
                } else {
                    offset + 1.6 * amplitude
                },
                velocity_limit: 1.5 * peak_speed,
                scaled_velocity_limit: Some(1.2 * peak_speed),
                acceleration_limit: (j < 4).then_some(1.4 * amplitude * omega * omega),
            }
        })
        .collect();
    let points = (0..200)
        .map(|i| {
            let s = i as f64 / 199.0;
            [
                0.3 + 0.3 * s,
                0.25 * (PI * s).sin() - 0.1,
                0.2 + 0.3 * s * (1.0 - s),
            ]
        })
        .collect();
    PlotInput {
        title: "pick_and_place <demo> & co".to_owned(),
        subtitle: "4.0 s · 6 joints · peak TCP speed 0.42 m/s".to_owned(),
        times_s,
        joints,
        tcp: Some(TcpPath {
            frame: "base_link".to_owned(),
            points,
            // On the path at s = 0, 1/3, 2/3, 1.
            waypoints: vec![
                [0.3, -0.1, 0.2],
                [0.4, 0.25 * (PI / 3.0).sin() - 0.1, 0.2 + 0.3 * 2.0 / 9.0],
                [0.5, 0.25 * (PI / 3.0).sin() - 0.1, 0.2 + 0.3 * 2.0 / 9.0],
                [0.6, -0.1, 0.2],
            ],
        }),
        base: None,
    }
}

/// A mobile base with its velocity joints and a four-point route.
fn base_input() -> PlotInput {
    let mut input = arm_input();
    input.title = "scout_patrol".to_owned();
    input.subtitle = "4.0 s · 2 wheel joints · route of 4 points".to_owned();
    input.joints.truncate(2);
    input.tcp = None;
    let route = vec![[0.0, 0.0], [2.0, 0.0], [2.0, 1.5], [0.5, 2.0]];
    let tracked = (0..=60)
        .map(|i| {
            let s = i as f64 / 20.0;
            let leg = (s.floor() as usize).min(2);
            let f = s - leg as f64;
            let (a, b) = (route[leg], route[leg + 1]);
            // Cutting the corners a little, as a tracking controller does.
            let cut = 0.08 * (PI * f).sin();
            [
                a[0] + f * (b[0] - a[0]) - cut * (b[1] - a[1]),
                a[1] + f * (b[1] - a[1]) + cut * (b[0] - a[0]),
            ]
        })
        .collect();
    input.base = Some(BasePath {
        frame: "odom".to_owned(),
        route,
        tracked,
    });
    input
}

/// An RGB image decoded from PNG bytes.
struct Image {
    width: usize,
    height: usize,
    rgb: Vec<u8>,
}

impl Image {
    fn decode(bytes: &[u8]) -> Image {
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().expect("PNG header");
        let size = reader.output_buffer_size().expect("buffer size");
        let mut rgb = vec![0; size];
        let info = reader.next_frame(&mut rgb).expect("PNG frame");
        assert_eq!(info.color_type, png::ColorType::Rgb);
        rgb.truncate(info.buffer_size());
        Image {
            width: info.width as usize,
            height: info.height as usize,
            rgb,
        }
    }

    fn pixel(&self, x: i32, y: i32) -> Option<Rgb> {
        let (x, y) = (usize::try_from(x).ok()?, usize::try_from(y).ok()?);
        if x >= self.width || y >= self.height {
            return None;
        }
        let at = 3 * (y * self.width + x);
        Some([self.rgb[at], self.rgb[at + 1], self.rgb[at + 2]])
    }

    /// Whether `colour` is within `radius` pixels (square) of (x, y).
    fn near(&self, (x, y): (i32, i32), radius: i32, colour: Rgb) -> bool {
        (-radius..=radius)
            .any(|dy| (-radius..=radius).any(|dx| self.pixel(x + dx, y + dy) == Some(colour)))
    }

    /// The fraction of the panel's columns with `colour` on row `y` (±1 px).
    fn row_coverage(&self, panel: &Panel, y: i32, colour: Rgb) -> f64 {
        let [x0, _, x1, _] = panel.area;
        let hits = (x0..=x1)
            .filter(|&x| (-1..=1).any(|dy| self.pixel(x, y + dy) == Some(colour)))
            .count();
        hits as f64 / f64::from(x1 - x0 + 1)
    }
}

fn panel(plot: &Plot, kind: PanelKind, joint: Option<usize>) -> &Panel {
    plot.layout.panel(kind, joint).expect("panel drawn")
}

#[test]
fn png_is_a_full_readable_picture_and_a_sample_is_written() {
    let input = arm_input();
    let plot = plot(&input, PlotFormat::Png).expect("plot");
    let image = Image::decode(&plot.bytes);
    assert_eq!(
        (image.width as u32, image.height as u32),
        (plot.layout.width, plot.layout.height)
    );
    assert_eq!(plot.layout.width, 1600);
    assert!(plot.layout.height >= 6 * 170, "{}", plot.layout.height);
    assert_eq!(plot.layout.panels.len(), 6 * 3 + 2);
    let colours: HashSet<Rgb> = image.rgb.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    assert!(colours.len() > 50, "only {} colours", colours.len());
    for colour in [
        CURVE_COLOUR,
        LIMIT_COLOUR,
        SCALED_LIMIT_COLOUR,
        WAYPOINT_COLOUR,
    ] {
        assert!(colours.contains(&colour), "{colour:?} missing");
    }
    // Same input, same bytes.
    assert_eq!(
        plot.bytes,
        orcestra_plot::plot(&input, PlotFormat::Png).unwrap().bytes
    );
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/plot-samples");
    std::fs::create_dir_all(&dir).expect("sample folder");
    std::fs::write(dir.join("arm.png"), &plot.bytes).expect("sample written");
    let base = orcestra_plot::plot(&base_input(), PlotFormat::Png).expect("base plot");
    std::fs::write(dir.join("base.png"), &base.bytes).expect("sample written");
}

#[test]
fn panels_do_not_overlap_and_lie_inside_the_image() {
    let plot = plot(&arm_input(), PlotFormat::Png).unwrap();
    let panels = &plot.layout.panels;
    for (i, a) in panels.iter().enumerate() {
        let [x0, y0, x1, y1] = a.area;
        assert!(
            x0 >= 0 && y0 >= 0 && x1 < 1600 && y1 < plot.layout.height as i32,
            "{a:?}"
        );
        assert!(x1 - x0 > 150 && y1 - y0 > 80, "{a:?}");
        for b in &panels[i + 1..] {
            let [u0, v0, u1, v1] = b.area;
            assert!(
                x1 < u0 || u1 < x0 || y1 < v0 || v1 < y0,
                "{a:?} overlaps {b:?}"
            );
        }
    }
}

#[test]
fn limit_lines_lie_at_their_values() {
    let input = arm_input();
    let plot = plot(&input, PlotFormat::Png).unwrap();
    let image = Image::decode(&plot.bytes);
    let joint = &input.joints[0];
    let position = panel(&plot, PanelKind::Position, Some(0));
    for limit in [joint.lower, joint.upper] {
        let (_, y) = position.to_pixel(1.0, limit);
        let coverage = image.row_coverage(position, y, LIMIT_COLOUR);
        assert!(
            coverage > 0.9,
            "position limit {limit} at row {y}: {coverage}"
        );
    }
    let velocity = panel(&plot, PanelKind::Velocity, Some(0));
    for limit in [joint.velocity_limit, -joint.velocity_limit] {
        let (_, y) = velocity.to_pixel(1.0, limit);
        let coverage = image.row_coverage(velocity, y, LIMIT_COLOUR);
        assert!(
            coverage > 0.9,
            "velocity limit {limit} at row {y}: {coverage}"
        );
    }
    let scaled = joint.scaled_velocity_limit.unwrap();
    for limit in [scaled, -scaled] {
        let (_, y) = velocity.to_pixel(1.0, limit);
        let coverage = image.row_coverage(velocity, y, SCALED_LIMIT_COLOUR);
        assert!(
            (0.35..0.85).contains(&coverage),
            "dashed limit {limit} at row {y}: {coverage}"
        );
    }
    let acceleration = panel(&plot, PanelKind::Acceleration, Some(0));
    let a_max = joint.acceleration_limit.unwrap();
    let (_, y) = acceleration.to_pixel(1.0, -a_max);
    assert!(image.row_coverage(acceleration, y, LIMIT_COLOUR) > 0.9);
    // Midway between the limits there is no limit line.
    let (_, y) = position.to_pixel(1.0, 0.5 * (joint.lower + joint.upper));
    assert!(image.row_coverage(position, y, LIMIT_COLOUR) < 0.05);
    // A continuous joint has no position limit lines anywhere in its panel.
    let continuous = panel(&plot, PanelKind::Position, Some(5));
    let [_, y0, _, y1] = continuous.area;
    assert!((y0..=y1).all(|y| image.row_coverage(continuous, y, LIMIT_COLOUR) < 0.05));
    // The y range includes the limits.
    assert!(position.y_range.0 < joint.lower && position.y_range.1 > joint.upper);
}

#[test]
fn curves_pass_through_their_samples() {
    let input = arm_input();
    let plot = plot(&input, PlotFormat::Png).unwrap();
    let image = Image::decode(&plot.bytes);
    for (j, joint) in input.joints.iter().enumerate() {
        for (kind, values) in [
            (PanelKind::Position, &joint.positions),
            (PanelKind::Velocity, &joint.velocities),
            (PanelKind::Acceleration, &joint.accelerations),
        ] {
            let panel = panel(&plot, kind, Some(j));
            for k in (5..SAMPLES - 5).step_by(37) {
                let pixel = panel.to_pixel(input.times_s[k], values[k]);
                assert!(panel.contains_pixel(pixel.0, pixel.1), "{kind:?} {j} {k}");
                assert!(
                    image.near(pixel, 2, CURVE_COLOUR),
                    "{kind:?} joint {j} sample {k} at {pixel:?}"
                );
            }
            // And not where the curve is not: far above it in mid-panel.
            let k = SAMPLES / 2;
            let far = panel.to_pixel(input.times_s[k], panel.y_range.1);
            let own = panel.to_pixel(input.times_s[k], values[k]);
            if own.1 - far.1 > 20 {
                assert!(
                    !image.near((far.0, far.1 + 8), 2, CURVE_COLOUR),
                    "{kind:?} joint {j}"
                );
            }
        }
    }
}

#[test]
fn waypoints_and_route_points_are_drawn_where_they_are() {
    let input = arm_input();
    let plot = plot(&input, PlotFormat::Png).unwrap();
    let image = Image::decode(&plot.bytes);
    let top = panel(&plot, PanelKind::TcpTop, None);
    let side = panel(&plot, PanelKind::TcpSide, None);
    for waypoint in &input.tcp.as_ref().unwrap().waypoints {
        let pixel = top.to_pixel(waypoint[0], waypoint[1]);
        assert_eq!(
            image.pixel(pixel.0, pixel.1),
            Some(WAYPOINT_COLOUR),
            "top {waypoint:?}"
        );
        let pixel = side.to_pixel(waypoint[0], waypoint[2]);
        assert_eq!(
            image.pixel(pixel.0, pixel.1),
            Some(WAYPOINT_COLOUR),
            "side {waypoint:?}"
        );
    }
    let path = &input.tcp.as_ref().unwrap().points;
    for point in path.iter().step_by(23).skip(1) {
        assert!(
            image.near(top.to_pixel(point[0], point[1]), 2, CURVE_COLOUR),
            "{point:?}"
        );
    }
    // Equal scale: one metre spans as many pixels across as up.
    for view in [top, side] {
        let (x0, y0) = view.to_pixel(0.0, 0.0);
        let (x1, y1) = view.to_pixel(0.2, 0.2);
        assert!(((x1 - x0) - (y0 - y1)).abs() <= 1, "{view:?}");
    }

    let input = base_input();
    let plot = orcestra_plot::plot(&input, PlotFormat::Png).unwrap();
    let image = Image::decode(&plot.bytes);
    assert!(plot.layout.panel(PanelKind::TcpTop, None).is_none());
    let route = panel(&plot, PanelKind::Route, None);
    let base = input.base.as_ref().unwrap();
    for point in &base.route {
        let pixel = route.to_pixel(point[0], point[1]);
        assert_eq!(
            image.pixel(pixel.0, pixel.1),
            Some(WAYPOINT_COLOUR),
            "{point:?}"
        );
    }
    for point in base.tracked.iter().skip(3).step_by(7) {
        assert!(
            image.near(route.to_pixel(point[0], point[1]), 2, CURVE_COLOUR),
            "{point:?}"
        );
    }
    let colours: HashSet<Rgb> = image.rgb.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    assert!(colours.contains(&ROUTE_COLOUR));
}

#[test]
fn path_views_alone_fill_the_width() {
    let mut input = base_input();
    input.joints.clear();
    let plot = plot(&input, PlotFormat::Png).unwrap();
    assert_eq!(plot.layout.panels.len(), 1);
    let route = &plot.layout.panels[0];
    assert!(route.area[2] - route.area[0] > 1000, "{route:?}");
    Image::decode(&plot.bytes);
}

#[test]
fn svg_holds_the_title_and_the_curves() {
    let input = arm_input();
    let plot = plot(&input, PlotFormat::Svg).expect("svg");
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/plot-samples");
    std::fs::create_dir_all(&dir).expect("sample folder");
    std::fs::write(dir.join("arm.svg"), &plot.bytes).expect("sample written");
    let svg = String::from_utf8(plot.bytes).expect("utf-8");
    assert!(
        svg.starts_with("<svg") || svg.starts_with("<?xml"),
        "{}",
        &svg[..40]
    );
    assert!(svg.trim_end().ends_with("</svg>"));
    assert!(
        svg.contains("pick_and_place &lt;demo&gt; &amp; co"),
        "title escaped"
    );
    assert!(svg.contains("joint_6"));
    assert!(svg.contains("<polyline") || svg.contains("<path"));
    assert!(
        svg.matches("<polyline").count() >= 18 * 2,
        "curves and limit lines"
    );
    assert!(
        svg.matches("<circle").count() >= 8,
        "waypoints in both views"
    );
    assert_eq!(svg.matches("<svg").count(), svg.matches("</svg>").count());
    assert_eq!(plot.layout.panels.len(), 20);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let mut input = arm_input();
    input.joints[3].velocities.pop();
    match plot(&input, PlotFormat::Png) {
        Err(PlotError::LengthMismatch {
            expected, found, ..
        }) => {
            assert_eq!((expected, found), (SAMPLES, SAMPLES - 1));
        }
        other => panic!("{other:?}"),
    }
    let mut input = arm_input();
    input.joints[1].positions[17] = f64::NAN;
    match plot(&input, PlotFormat::Svg) {
        Err(PlotError::NonFinite {
            index: 17, series, ..
        }) => assert!(series.contains("joint_2")),
        other => panic!("{other:?}"),
    }
    let mut input = arm_input();
    input.tcp.as_mut().unwrap().waypoints[2][1] = f64::INFINITY;
    assert!(matches!(
        plot(&input, PlotFormat::Png),
        Err(PlotError::NonFinite { index: 2, .. })
    ));
    let mut input = arm_input();
    input.times_s.clear();
    assert!(matches!(
        plot(&input, PlotFormat::Png),
        Err(PlotError::NoSamples)
    ));
    let mut input = arm_input();
    input.times_s.swap(10, 11);
    assert!(matches!(
        plot(&input, PlotFormat::Png),
        Err(PlotError::TimeNotMonotonic { index: 11, .. })
    ));
    let mut input = arm_input();
    input.joints[0].lower = 3.0;
    input.joints[0].upper = -3.0;
    assert!(matches!(
        plot(&input, PlotFormat::Png),
        Err(PlotError::InvalidLimits { .. })
    ));
    let mut input = arm_input();
    input.joints[0].scaled_velocity_limit = Some(f64::NAN);
    assert!(matches!(
        plot(&input, PlotFormat::Png),
        Err(PlotError::InvalidLimits { .. })
    ));
    let empty = PlotInput {
        times_s: vec![0.0],
        ..PlotInput::default()
    };
    assert!(matches!(
        plot(&empty, PlotFormat::Png),
        Err(PlotError::NothingToPlot)
    ));
}

#[test]
fn degenerate_but_valid_input_still_draws() {
    let mut input = arm_input();
    input.times_s = vec![0.0];
    for joint in &mut input.joints {
        joint.positions = vec![0.1];
        joint.velocities = vec![0.0];
        joint.accelerations = vec![0.0];
        joint.velocity_limit = f64::INFINITY;
        joint.scaled_velocity_limit = None;
    }
    input.tcp = Some(TcpPath {
        frame: "world".to_owned(),
        points: vec![[0.1, 0.2, 0.3]],
        waypoints: vec![],
    });
    let plot = plot(&input, PlotFormat::Png).expect("drawn");
    Image::decode(&plot.bytes);
}

#[test]
fn format_follows_the_extension() {
    assert_eq!(
        PlotFormat::from_path(Path::new("out/plot.PNG")),
        Some(PlotFormat::Png)
    );
    assert_eq!(
        PlotFormat::from_path(Path::new("a.b.svg")),
        Some(PlotFormat::Svg)
    );
    assert_eq!(PlotFormat::from_path(Path::new("plot.jpg")), None);
    assert_eq!(PlotFormat::from_path(Path::new("svg")), None);
}

#[test]
fn long_series_are_thinned_but_keep_their_shape() {
    let samples = 60_000;
    let times_s: Vec<f64> = (0..samples).map(|i| i as f64 * 1e-3).collect();
    let wave = |t: f64| (2.0 * PI * 0.5 * t).sin() + 0.2 * (2.0 * PI * 7.0 * t).sin();
    let joint = JointSeries {
        name: "wrist".to_owned(),
        positions: times_s.iter().map(|&t| wave(t)).collect(),
        velocities: vec![0.0; samples],
        accelerations: vec![0.0; samples],
        lower: -2.0,
        upper: 2.0,
        velocity_limit: 1.0,
        ..JointSeries::default()
    };
    let input = PlotInput {
        times_s,
        joints: vec![joint],
        ..PlotInput::default()
    };
    let svg = plot(&input, PlotFormat::Svg).unwrap();
    assert!(
        svg.bytes.len() < 400_000,
        "SVG of {} bytes",
        svg.bytes.len()
    );
    let png = plot(&input, PlotFormat::Png).unwrap();
    let image = Image::decode(&png.bytes);
    let position = panel(&png, PanelKind::Position, Some(0));
    for k in (1_000..samples - 1_000).step_by(4_999) {
        let pixel = position.to_pixel(input.times_s[k], input.joints[0].positions[k]);
        assert!(
            image.near(pixel, 2, CURVE_COLOUR),
            "sample {k} at {pixel:?}"
        );
    }
}
