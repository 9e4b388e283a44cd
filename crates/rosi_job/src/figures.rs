//! The pictures of `report.html`: a top-view schematic of the cell (robot bases with their
//! reach, the table, the workpiece outline) and views of the workpiece.

use std::fmt::Write as _;

use rosi_core::math::{Point3, Vector3};
use rosi_core::mesh::TriMesh;
use rosi_robot::{RobotModel, RobotModelId};

use crate::render::{mesh_svg, RenderOptions, View};
use crate::report::Report;

/// The horizontal reach of the wrist centre from axis 1 (m): a1 + c2 + √(a2² + c3²).
#[must_use]
pub fn wrist_reach(id: RobotModelId) -> f64 {
    let o = *RobotModel::from_id(id).opw();
    o.a1 + o.c2 + (o.a2 * o.a2 + o.c3 * o.c3).sqrt()
}

/// The 2-D convex hull (counter-clockwise) of the points' x/y.
fn hull_xy(points: &[Point3]) -> Vec<[f64; 2]> {
    let mut p: Vec<[f64; 2]> = points.iter().map(|q| [q.x, q.y]).collect();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut lower: Vec<[f64; 2]> = Vec::new();
    for &q in &p {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], q) <= 0.0 {
            lower.pop();
        }
        lower.push(q);
    }
    let mut upper: Vec<[f64; 2]> = Vec::new();
    for &q in p.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], q) <= 0.0 {
            upper.pop();
        }
        upper.push(q);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// A top view of the cell as SVG (world x to the right, y up; 1 px = `scale` m⁻¹).
#[must_use]
pub fn cell_top_view_svg(
    rep: &Report,
    world: &TriMesh,
    project: Option<&rosi_cell::Project>,
) -> String {
    // World extent: robots with reach, the part.
    let mut items: Vec<([f64; 2], f64)> = Vec::new();
    for r in &rep.robots {
        let reach = r.model.parse::<RobotModelId>().map_or(1.5, wrist_reach);
        items.push((
            [r.base_world.pos_mm[0] * 1e-3, r.base_world.pos_mm[1] * 1e-3],
            reach,
        ));
    }
    let hull = hull_xy(world.positions());
    for h in &hull {
        items.push((*h, 0.0));
    }
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (c, r) in &items {
        x0 = x0.min(c[0] - r);
        x1 = x1.max(c[0] + r);
        y0 = y0.min(c[1] - r);
        y1 = y1.max(c[1] + r);
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (-1.0, 1.0, -1.0, 1.0);
    }
    let margin = 0.15;
    let (w_m, h_m) = (x1 - x0 + 2.0 * margin, y1 - y0 + 2.0 * margin);
    let width = 640.0;
    let s = width / w_m;
    let height = (h_m * s).ceil();
    let tx = |x: f64| (x - x0 + margin) * s;
    let ty = |y: f64| height - (y - y0 + margin) * s;

    let mut svg = String::new();
    let _ = write!(
        svg,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" viewBox=\"0 0 {width:.0} {height:.0}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"#fafafa\"/>\n"
    );
    // 0.5 m grid.
    let mut g = (x0 / 0.5).floor() * 0.5;
    while g <= x1 + margin {
        let _ = writeln!(
            svg,
            "<line x1=\"{:.1}\" y1=\"0\" x2=\"{:.1}\" y2=\"{height:.0}\" stroke=\"#e4e4e4\"/>",
            tx(g),
            tx(g)
        );
        g += 0.5;
    }
    let mut g = (y0 / 0.5).floor() * 0.5;
    while g <= y1 + margin {
        let _ = writeln!(
            svg,
            "<line x1=\"0\" y1=\"{:.1}\" x2=\"{width:.0}\" y2=\"{:.1}\" stroke=\"#e4e4e4\"/>",
            ty(g),
            ty(g)
        );
        g += 0.5;
    }
    if let Some(p) = project {
        let hd = &p.holder;
        let corners = [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]
            .map(|[a, b]| hd.pose * Point3::new(a * hd.top_size[0], b * hd.top_size[1], 0.0));
        let pts: Vec<String> = corners
            .iter()
            .map(|c| format!("{:.1},{:.1}", tx(c.x), ty(c.y)))
            .collect();
        let _ = writeln!(
            svg,
            "<polygon points=\"{}\" fill=\"#d9c7a7\" stroke=\"#8a7350\"/>",
            pts.join(" ")
        );
    }
    if hull.len() >= 3 {
        let pts: Vec<String> = hull
            .iter()
            .map(|c| format!("{:.1},{:.1}", tx(c[0]), ty(c[1])))
            .collect();
        let _ = writeln!(
            svg,
            "<polygon points=\"{}\" fill=\"#7fa7d9\" fill-opacity=\"0.8\" stroke=\"#2b5c99\"/>",
            pts.join(" ")
        );
    }
    let colours = ["#c0392b", "#27ae60"];
    for (i, r) in rep.robots.iter().enumerate() {
        let c = colours[i % 2];
        let (bx, by) = (r.base_world.pos_mm[0] * 1e-3, r.base_world.pos_mm[1] * 1e-3);
        let reach = r.model.parse::<RobotModelId>().map_or(1.5, wrist_reach);
        let q = r.base_world.quat;
        let rot = rosi_core::math::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            q[0], q[1], q[2], q[3],
        ));
        let xdir = rot * Vector3::x();
        let _ = writeln!(svg, "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"{:.1}\" fill=\"none\" stroke=\"{c}\" stroke-dasharray=\"6 4\"/>", tx(bx), ty(by), reach * s);
        let _ = writeln!(
            svg,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"{:.1}\" fill=\"{c}\"/>",
            tx(bx),
            ty(by),
            0.25 * s
        );
        let _ = writeln!(
            svg,
            "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#000\" stroke-width=\"2\"/>",
            tx(bx), ty(by), tx(bx + 0.4 * xdir.x), ty(by + 0.4 * xdir.y)
        );
        let _ = writeln!(
            svg,
            "<text x=\"{:.1}\" y=\"{:.1}\" fill=\"{c}\">{} {} ({})</text>",
            tx(bx) - 60.0,
            ty(by) + 0.32 * s + 14.0,
            r.task,
            r.model,
            r.role
        );
    }
    let _ = writeln!(svg, "<text x=\"8\" y=\"16\" fill=\"#333\">top view, grid 0.5 m; dashed: wrist-centre reach; black: base x axis</text>");
    svg.push_str("</svg>\n");
    svg
}

/// The figures section of `report.html`.
#[must_use]
pub fn report_figures(
    world: &TriMesh,
    rep: &Report,
    project: Option<&rosi_cell::Project>,
) -> String {
    let mut h = String::new();
    h.push_str("<figure>");
    h.push_str(&cell_top_view_svg(rep, world, project));
    h.push_str(
        "<figcaption>The cell from above: robots, table and workpiece.</figcaption></figure>\n",
    );
    for (view, caption) in [
        (
            View::Iso,
            "The workpiece as planned, coloured by CAD face (feature edges dark).",
        ),
        (View::Top, "The workpiece from above."),
    ] {
        let opts = RenderOptions {
            width: 520,
            height: 400,
            view,
            ..Default::default()
        };
        h.push_str("<figure>");
        h.push_str(&mesh_svg(world, &opts));
        let _ = writeln!(h, "<figcaption>{caption}</figcaption></figure>");
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square_with_inner_point() {
        let pts = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.5, 0.5, 0.0),
        ];
        assert_eq!(hull_xy(&pts).len(), 4);
    }

    #[test]
    fn reach_of_the_2400_is_about_one_and_a_half_metres() {
        let r = wrist_reach(RobotModelId::IRB2400_16);
        assert!((r - 1.572).abs() < 0.01, "{r}");
    }
}
