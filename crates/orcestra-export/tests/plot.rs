//! The plot of what an export runs, on the real example episodes: the picture is not
//! blank, each limit line lies at its value, the curves pass through the exported samples,
//! the taught waypoints and route points are where the motion puts them.

mod support;

use orcestra_export::{PlotFormat, Program, plot_job};
use orcestra_plot::{
    CURVE_COLOUR, LIMIT_COLOUR, PanelKind, Rgb, SCALED_LIMIT_COLOUR, WAYPOINT_COLOUR,
};
use support::example_job;

struct Image {
    width: usize,
    height: usize,
    rgb: Vec<u8>,
}

impl Image {
    fn decode(bytes: &[u8]) -> Image {
        let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
            .read_info()
            .unwrap();
        let mut rgb = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut rgb).unwrap();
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
        (x < self.width && y < self.height).then(|| {
            let at = 3 * (y * self.width + x);
            [self.rgb[at], self.rgb[at + 1], self.rgb[at + 2]]
        })
    }

    fn near(&self, (x, y): (i32, i32), r: i32, colour: Rgb) -> bool {
        (-r..=r).any(|dy| (-r..=r).any(|dx| self.pixel(x + dx, y + dy) == Some(colour)))
    }

    /// The fraction of the columns of `area` with `colour` on row `y` (±1 px).
    fn row_coverage(&self, area: [i32; 4], y: i32, colour: Rgb) -> f64 {
        let hits = (area[0]..=area[2])
            .filter(|&x| (-1..=1).any(|dy| self.pixel(x, y + dy) == Some(colour)))
            .count();
        hits as f64 / f64::from(area[2] - area[0] + 1)
    }
}

#[test]
fn the_ur3_plot_draws_its_limits_curves_and_waypoints_where_they_belong() {
    let (_, job) = example_job("ur3_pick_and_place");
    let plot = plot_job(&job, PlotFormat::Png).unwrap();
    let image = Image::decode(&plot.bytes);
    let colours: std::collections::HashSet<Rgb> =
        image.rgb.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    assert!(colours.len() > 20, "not blank: {} colours", colours.len());
    let Program::Arm(arm) = &job.program else {
        panic!()
    };
    let rate = job.provenance.playback_rate;
    for j in [0, 2, 5] {
        let limits = arm.limits[j];
        let position = plot.layout.panel(PanelKind::Position, Some(j)).unwrap();
        for value in [limits.lower, limits.upper]
            .into_iter()
            .filter(|v| v.is_finite())
        {
            let (_, y) = position.to_pixel(1.0, value);
            let c = image.row_coverage(position.area, y, LIMIT_COLOUR);
            assert!(c > 0.9, "joint {j} limit {value}: {c}");
        }
        let velocity = plot.layout.panel(PanelKind::Velocity, Some(j)).unwrap();
        let (_, y) = velocity.to_pixel(1.0, rate * limits.velocity);
        let c = image.row_coverage(velocity.area, y, SCALED_LIMIT_COLOUR);
        assert!(c > 0.3, "joint {j} rho·v_max dashed line: {c}");
        for k in (0..arm.trajectory.points.len()).step_by(37) {
            let p = &arm.trajectory.points[k];
            let at = position.to_pixel(p.time_from_start, p.positions[j]);
            assert!(
                image.near(at, 2, CURVE_COLOUR),
                "joint {j} sample {k} at {at:?}"
            );
            let at = velocity.to_pixel(p.time_from_start, p.velocities[j]);
            assert!(
                image.near(at, 2, CURVE_COLOUR),
                "joint {j} speed {k} at {at:?}"
            );
        }
    }
    let top = plot.layout.panel(PanelKind::TcpTop, None).unwrap();
    let side = plot.layout.panel(PanelKind::TcpSide, None).unwrap();
    for &k in &arm.waypoint_samples {
        let tcp = arm
            .tool0
            .fk(&arm.trajectory.points[k].positions)
            .translation
            .vector;
        assert!(
            image.near(top.to_pixel(tcp.x, tcp.y), 1, WAYPOINT_COLOUR),
            "waypoint {k} from the top"
        );
        assert!(
            image.near(side.to_pixel(tcp.x, tcp.z), 1, WAYPOINT_COLOUR),
            "waypoint {k} from the side"
        );
    }
}

#[test]
fn the_scout_plot_shows_its_route_points() {
    let (_, job) = example_job("scout_patrol");
    let plot = plot_job(&job, PlotFormat::Png).unwrap();
    let image = Image::decode(&plot.bytes);
    let Program::Base(base) = &job.program else {
        panic!()
    };
    let route = plot.layout.panel(PanelKind::Route, None).unwrap();
    for p in &base.base_from_route {
        assert!(
            image.near(route.to_pixel(p[0], p[1]), 1, WAYPOINT_COLOUR),
            "route point {p:?}"
        );
    }
    let svg = plot_job(&job, PlotFormat::Svg).unwrap();
    assert!(
        String::from_utf8(svg.bytes)
            .unwrap()
            .contains("scout_patrol")
    );
}
