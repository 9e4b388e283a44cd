//! The generators of the six built-in shapes.

use std::collections::HashMap;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

use rosi_core::math::Point3;
use rosi_core::mesh::TriMesh;

use crate::builder::{choose_spacing, zip, Builder, OpenChain};
use crate::dims::{self, cap_sphere_radius};
use crate::revolve::{Piece, Profile, Seg};

/// Row spacing over column spacing of an equilateral-triangle lattice.
const ROW: f64 = 0.866_025_403_784_438_6;

fn revolved(profile: &Profile, target: usize) -> TriMesh {
    let h = choose_spacing(target, profile.guess(target), |h| profile.count(h));
    profile.build(h)
}

/// CAD faces: 0 bottom, 1 rim, 2 top of the disc, 3 dome.
pub(crate) fn demonstrator(target: usize) -> TriMesh {
    let r = dims::DEMONSTRATOR_DIAMETER / 2.0;
    let t = dims::DEMONSTRATOR_DISC_THICKNESS;
    let a = dims::DEMONSTRATOR_DOME_DIAMETER / 2.0;
    let hd = dims::DEMONSTRATOR_DOME_HEIGHT;
    let rho = cap_sphere_radius(a, hd);
    let zc = t + hd - rho;
    let profile = Profile {
        pieces: vec![
            Piece {
                seg: Seg::Line {
                    a: [0.0, 0.0],
                    b: [r, 0.0],
                },
                cad: 0,
            },
            Piece {
                seg: Seg::Line {
                    a: [r, 0.0],
                    b: [r, t],
                },
                cad: 1,
            },
            Piece {
                seg: Seg::Line {
                    a: [r, t],
                    b: [a, t],
                },
                cad: 2,
            },
            Piece {
                seg: Seg::Arc {
                    c: [0.0, zc],
                    r: rho,
                    a0: (t - zc).atan2(a),
                    a1: FRAC_PI_2,
                },
                cad: 3,
            },
        ],
        closed: false,
    };
    revolved(&profile, target)
}

/// One CAD face.
pub(crate) fn torus(target: usize) -> TriMesh {
    let big = dims::TORUS_MAJOR_RADIUS;
    let small = dims::TORUS_MINOR_RADIUS;
    let profile = Profile {
        pieces: vec![Piece {
            seg: Seg::Arc {
                c: [big, small],
                r: small,
                a0: -FRAC_PI_2,
                a1: 1.5 * PI,
            },
            cad: 0,
        }],
        closed: true,
    };
    revolved(&profile, target)
}

/// CAD faces: 0 outer surface, 1 rim, 2 inner surface.
pub(crate) fn bowl(target: usize) -> TriMesh {
    let r = dims::BOWL_DIAMETER / 2.0;
    let h = dims::BOWL_DEPTH;
    let w = dims::BOWL_WALL;
    let rho = cap_sphere_radius(r, h);
    let ri = ((rho - w).powi(2) - (rho - h).powi(2)).sqrt();
    let profile = Profile {
        pieces: vec![
            Piece {
                seg: Seg::Arc {
                    c: [0.0, rho],
                    r: rho,
                    a0: -FRAC_PI_2,
                    a1: (h - rho).atan2(r),
                },
                cad: 0,
            },
            Piece {
                seg: Seg::Line {
                    a: [r, h],
                    b: [ri, h],
                },
                cad: 1,
            },
            Piece {
                seg: Seg::Arc {
                    c: [0.0, rho],
                    r: rho - w,
                    a0: (h - rho).atan2(ri),
                    a1: -FRAC_PI_2,
                },
                cad: 2,
            },
        ],
        closed: false,
    };
    revolved(&profile, target)
}

/// `n × n` quads per face; CAD faces `2·axis + (1 on the + side)`: 0 −x, 1 +x, 2 −y, 3 +y,
/// 4 bottom, 5 top.
pub(crate) fn cube(target: usize) -> TriMesh {
    #[expect(
        clippy::cast_precision_loss,
        reason = "triangle counts are far below 2⁵²"
    )]
    let t = target as f64;
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "small, ≥ 0"
    )]
    let n = ((t / 12.0).sqrt().round() as u32).max(1);
    let e = dims::CUBE_EDGE;
    let nf = f64::from(n);
    let mut b = Builder::with_capacity(12 * (n as usize).pow(2));
    let mut ids: HashMap<[u32; 3], u32> = HashMap::new();
    let mut vid = |b: &mut Builder, l: [u32; 3]| -> u32 {
        *ids.entry(l).or_insert_with(|| {
            let c = l.map(|i| f64::from(i) / nf);
            b.vertex(Point3::new((c[0] - 0.5) * e, (c[1] - 0.5) * e, c[2] * e))
        })
    };
    for d in 0..3 {
        for (side, fixed) in [(0u32, 0u32), (1, n)] {
            let cad = 2 * d as u32 + side;
            // e_u × e_v = e_d; swap on the − side so the normal points out.
            let (mut au, mut av) = ((d + 1) % 3, (d + 2) % 3);
            if side == 0 {
                std::mem::swap(&mut au, &mut av);
            }
            let lat = |u: u32, v: u32| {
                let mut l = [0u32; 3];
                l[d] = fixed;
                l[au] = u;
                l[av] = v;
                l
            };
            for v in 0..n {
                for u in 0..n {
                    let q = [lat(u, v), lat(u + 1, v), lat(u + 1, v + 1), lat(u, v + 1)]
                        .map(|l| vid(&mut b, l));
                    b.quad(q, (u + v) % 2 == 1, cad);
                    if v == 0 {
                        b.feature(q[0], q[1]);
                    }
                    if v + 1 == n {
                        b.feature(q[3], q[2]);
                    }
                    if u == 0 {
                        b.feature(q[0], q[3]);
                    }
                    if u + 1 == n {
                        b.feature(q[1], q[2]);
                    }
                }
            }
        }
    }
    b.finish()
}

/// The height of the hood surface at `(x, y)`.
pub(crate) fn hood_height(x: f64, y: f64) -> f64 {
    let s = (x / (dims::HOOD_LENGTH / 2.0) + 1.0) / 2.0;
    let v = y / (dims::HOOD_WIDTH / 2.0);
    dims::HOOD_FALL * (1.0 - s * s) + dims::HOOD_CROWN * (1.0 - v * v) * (1.0 - 0.5 * s)
}

struct HoodGrid {
    nx: u32,
    ny: u32,
}

impl HoodGrid {
    fn new(h: f64) -> Self {
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "small, ≥ 0"
        )]
        let nx = ((dims::HOOD_LENGTH / h).round() as u32).max(1);
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "small, ≥ 0"
        )]
        let ny = ((dims::HOOD_WIDTH / (h * ROW)).round() as u32).max(1);
        Self { nx, ny }
    }

    fn count(&self) -> usize {
        self.ny as usize * (2 * self.nx as usize + 1)
    }
}

/// Rows along x, every other row shifted by half a step (near-equilateral triangles), each row
/// ending exactly on the straight boundary. One CAD face, normals up.
pub(crate) fn hood(target: usize) -> TriMesh {
    #[expect(
        clippy::cast_precision_loss,
        reason = "triangle counts are far below 2⁵²"
    )]
    let t = target.max(1) as f64;
    let area = dims::HOOD_LENGTH * dims::HOOD_WIDTH;
    let h0 = (4.0 * area / (3f64.sqrt() * t)).sqrt();
    let h = choose_spacing(target, h0, |h| HoodGrid::new(h).count());
    let g = HoodGrid::new(h);
    let (a, w) = (dims::HOOD_LENGTH / 2.0, dims::HOOD_WIDTH / 2.0);
    let dx = dims::HOOD_LENGTH / f64::from(g.nx);
    let mut b = Builder::with_capacity(g.count());
    let mut prev: Option<(Vec<u32>, Vec<f64>)> = None;
    for j in 0..=g.ny {
        let y = -w + dims::HOOD_WIDTH * f64::from(j) / f64::from(g.ny);
        let xs: Vec<f64> = if j % 2 == 0 {
            (0..=g.nx).map(|i| -a + dx * f64::from(i)).collect()
        } else {
            std::iter::once(-a)
                .chain((0..g.nx).map(|i| -a + dx * (f64::from(i) + 0.5)))
                .chain(std::iter::once(a))
                .collect()
        };
        let ids: Vec<u32> = xs
            .iter()
            .map(|&x| b.vertex(Point3::new(x, y, hood_height(x, y))))
            .collect();
        if let Some((pids, pxs)) = &prev {
            let lo = OpenChain {
                ids: pids,
                params: pxs,
            };
            let hi = OpenChain {
                ids: &ids,
                params: &xs,
            };
            zip(&mut b, &lo, &hi, 0);
        }
        prev = Some((ids, xs));
    }
    b.finish()
}

/// Side of the square blocks the plate is laid out in (a hole sits in the middle of a block).
const PLATE_BLOCK: f64 = 0.100;

struct PlatePlan {
    /// Segments per block side.
    n: u32,
    /// Radial layers of each hole's O-grid.
    layers: Vec<u32>,
    /// Layers of the side walls.
    wall: u32,
}

impl PlatePlan {
    fn blocks() -> (u32, u32) {
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "5 × 3"
        )]
        let b = (
            (dims::PLATE_LENGTH / PLATE_BLOCK).round() as u32,
            (dims::PLATE_WIDTH / PLATE_BLOCK).round() as u32,
        );
        b
    }

    fn new(n: u32) -> Self {
        let nf = f64::from(n);
        let layers = dims::PLATE_HOLES
            .iter()
            .map(|&(_, _, d)| {
                let rh = d / 2.0;
                // Mean distance from the block centre to its border: (4/π)·ln(1+√2)·B/2.
                let dist = 1.122_18 * PLATE_BLOCK / 2.0 - rh;
                let spacing = (TAU * rh / (4.0 * nf) + PLATE_BLOCK / nf) / 2.0;
                #[expect(
                    clippy::cast_possible_truncation,
                    clippy::cast_sign_loss,
                    reason = "≥ 0"
                )]
                let m = ((dist / spacing).round() as u32).max(1);
                m
            })
            .collect();
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "≥ 0"
        )]
        let wall = ((dims::PLATE_THICKNESS * nf / PLATE_BLOCK).round() as u32).max(1);
        Self { n, layers, wall }
    }

    fn count(&self) -> usize {
        let (bx, by) = Self::blocks();
        let n = self.n as usize;
        let holes = self.layers.len();
        let solid = (bx * by) as usize - holes;
        let face = solid * 2 * n * n
            + self
                .layers
                .iter()
                .map(|&m| 8 * n * m as usize)
                .sum::<usize>();
        let walls = 2 * self.wall as usize * (2 * (bx + by) as usize * n + holes * 4 * n);
        2 * face + walls
    }
}

/// A 2-D triangle mesh of the top face, lifted to the bottom (z = 0) and top (z = thickness)
/// and joined by walls around the outline and each hole. CAD faces: 0 top, 1 bottom, 2 side at
/// −y, 3 at +x, 4 at +y, 5 at −x, 6.. the hole walls in [`dims::PLATE_HOLES`] order.
pub(crate) fn plate_holes(target: usize) -> TriMesh {
    let mut n = 1;
    while PlatePlan::new(n + 1).count() <= target && n < 4096 {
        n += 1;
    }
    let (lo, hi) = (PlatePlan::new(n).count(), PlatePlan::new(n + 1).count());
    if hi.abs_diff(target) < lo.abs_diff(target) {
        n += 1;
    }
    let plan = PlatePlan::new(n);
    let (bx, by) = PlatePlan::blocks();
    let (nx, ny) = (bx * n, by * n);
    let (x0, y0) = (-dims::PLATE_LENGTH / 2.0, -dims::PLATE_WIDTH / 2.0);
    let step = PLATE_BLOCK / f64::from(n);

    // 2-D vertices: lattice points on demand, then the O-grid interiors.
    let mut xy: Vec<[f64; 2]> = Vec::new();
    let mut lattice: Vec<Option<u32>> = vec![None; ((nx + 1) * (ny + 1)) as usize];
    let mut lat = |xy: &mut Vec<[f64; 2]>, i: u32, j: u32| -> u32 {
        let k = (j * (nx + 1) + i) as usize;
        *lattice[k].get_or_insert_with(|| {
            let id = u32::try_from(xy.len()).expect("plate exceeds u32 vertices (bug)");
            xy.push([x0 + step * f64::from(i), y0 + step * f64::from(j)]);
            id
        })
    };
    let hole_block: Vec<(u32, u32)> = dims::PLATE_HOLES
        .iter()
        .map(|&(cx, cy, _)| {
            #[expect(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                reason = "≥ 0"
            )]
            let b = (
                ((cx - x0) / PLATE_BLOCK).floor() as u32,
                ((cy - y0) / PLATE_BLOCK).floor() as u32,
            );
            b
        })
        .collect();
    let mut tris: Vec<[u32; 3]> = Vec::with_capacity(plan.count());
    let quad = |tris: &mut Vec<[u32; 3]>, xy: &[[f64; 2]], v: [u32; 4], alt: Split| {
        let [a, b, c, d] = v;
        let alt = match alt {
            Split::Alternate(alt) => alt,
            // The diagonal whose worse triangle is better.
            Split::Best => {
                let q = |i: u32, j: u32, k: u32| {
                    quality_2d(xy[i as usize], xy[j as usize], xy[k as usize])
                };
                q(a, b, d).min(q(b, c, d)) > q(a, b, c).min(q(a, c, d))
            }
        };
        if alt {
            tris.push([a, b, d]);
            tris.push([b, c, d]);
        } else {
            tris.push([a, b, c]);
            tris.push([a, c, d]);
        }
    };
    for bj in 0..by {
        for bi in 0..bx {
            if hole_block.contains(&(bi, bj)) {
                continue;
            }
            for j in bj * n..(bj + 1) * n {
                for i in bi * n..(bi + 1) * n {
                    let v = [
                        lat(&mut xy, i, j),
                        lat(&mut xy, i + 1, j),
                        lat(&mut xy, i + 1, j + 1),
                        lat(&mut xy, i, j + 1),
                    ];
                    quad(&mut tris, &xy, v, Split::Alternate((i + j) % 2 == 1));
                }
            }
        }
    }
    // Hole rims (2-D ids, counter-clockwise) for the walls.
    let mut rims: Vec<Vec<u32>> = Vec::new();
    for (h, &(cx, cy, d)) in dims::PLATE_HOLES.iter().enumerate() {
        let (bi, bj) = hole_block[h];
        let (i0, j0) = (bi * n, bj * n);
        let m = plan.layers[h];
        let k4 = 4 * n;
        let square: Vec<u32> = (0..k4)
            .map(|k| {
                let (side, t) = (k / n, k % n);
                let (i, j) = match side {
                    0 => (i0 + t, j0),
                    1 => (i0 + n, j0 + t),
                    2 => (i0 + n - t, j0 + n),
                    _ => (i0, j0 + n - t),
                };
                lat(&mut xy, i, j)
            })
            .collect();
        let mut rings: Vec<Vec<u32>> = Vec::with_capacity(m as usize + 1);
        for l in 0..m {
            let s = f64::from(l) / f64::from(m);
            let ring = (0..k4)
                .map(|k| {
                    let th = -0.75 * PI + TAU * f64::from(k) / f64::from(k4);
                    let c = [cx + d / 2.0 * th.cos(), cy + d / 2.0 * th.sin()];
                    let q = xy[square[k as usize] as usize];
                    let id = u32::try_from(xy.len()).expect("plate exceeds u32 vertices (bug)");
                    xy.push([c[0] + s * (q[0] - c[0]), c[1] + s * (q[1] - c[1])]);
                    id
                })
                .collect();
            rings.push(ring);
        }
        rings.push(square);
        for l in 0..m as usize {
            for k in 0..k4 as usize {
                let k1 = (k + 1) % k4 as usize;
                let (r0, r1) = (&rings[l], &rings[l + 1]);
                // Radially outward × tangentially counter-clockwise = +z.
                quad(&mut tris, &xy, [r0[k], r1[k], r1[k1], r0[k1]], Split::Best);
            }
        }
        rims.push(rings.swap_remove(0));
    }
    let outline: Vec<(u32, u32)> = (0..nx)
        .map(|i| ((i, 0), 2))
        .chain((0..ny).map(|j| ((nx, j), 3)))
        .chain((0..nx).map(|i| ((nx - i, ny), 4)))
        .chain((0..ny).map(|j| ((0, ny - j), 5)))
        .map(|((i, j), cad)| (lat(&mut xy, i, j), cad))
        .collect();

    // Lift to 3-D.
    let n2 = u32::try_from(xy.len()).expect("plate exceeds u32 vertices (bug)");
    let th = dims::PLATE_THICKNESS;
    let mut b = Builder::with_capacity(plan.count());
    for z in [0.0, th] {
        for p in &xy {
            b.vertex(Point3::new(p[0], p[1], z));
        }
    }
    for t in &tris {
        b.tri(t[0] + n2, t[1] + n2, t[2] + n2, 0);
    }
    for t in &tris {
        b.tri(t[0], t[2], t[1], 1);
    }
    // Walls: a loop of 2-D ids walked with the solid on the left seen from outside.
    let wall = plan.wall;
    let walls = |b: &mut Builder, ring: &[u32], cads: &[u32], corners: &[bool]| {
        let levels: Vec<Vec<u32>> = (0..=wall)
            .map(|l| {
                if l == 0 {
                    ring.to_vec()
                } else if l == wall {
                    ring.iter().map(|&v| v + n2).collect()
                } else {
                    let z = th * f64::from(l) / f64::from(wall);
                    ring.iter()
                        .map(|&v| b.vertex(Point3::new(xy[v as usize][0], xy[v as usize][1], z)))
                        .collect()
                }
            })
            .collect();
        let len = ring.len();
        for k in 0..len {
            let k1 = (k + 1) % len;
            for l in 0..wall as usize {
                let q = [
                    levels[l][k],
                    levels[l][k1],
                    levels[l + 1][k1],
                    levels[l + 1][k],
                ];
                b.quad(q, (k + l) % 2 == 1, cads[k]);
                if corners[k] {
                    b.feature(q[0], q[3]);
                }
            }
            b.feature(levels[0][k], levels[0][k1]);
            b.feature(levels[wall as usize][k], levels[wall as usize][k1]);
        }
    };
    let ring: Vec<u32> = outline.iter().map(|o| o.0).collect();
    let cads: Vec<u32> = outline.iter().map(|o| o.1).collect();
    let corners: Vec<bool> = (0..outline.len())
        .map(|k| outline[k].1 != outline[(k + outline.len() - 1) % outline.len()].1)
        .collect();
    walls(&mut b, &ring, &cads, &corners);
    for (h, rim) in rims.iter().enumerate() {
        let rev: Vec<u32> = rim.iter().rev().copied().collect();
        let cad = 6 + u32::try_from(h).expect("few holes");
        walls(&mut b, &rev, &vec![cad; rev.len()], &vec![false; rev.len()]);
    }
    b.finish()
}

/// How to split a quad into two triangles.
#[derive(Clone, Copy)]
enum Split {
    /// Fixed: `true` takes the diagonal from the second to the fourth corner.
    Alternate(bool),
    /// The diagonal that gives the better worst triangle.
    Best,
}

/// 2·inradius / circumradius of a 2-D triangle (1 equilateral, 0 degenerate).
fn quality_2d(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    let l = |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).hypot(p[1] - q[1]);
    let (la, lb, lc) = (l(b, c), l(c, a), l(a, b));
    let area2 = ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).abs();
    if area2 <= 0.0 {
        return 0.0;
    }
    // r_in = area / s, r_circ = la·lb·lc / (4·area)  ⇒  2 r_in / r_circ = 8 area² / (s·la·lb·lc)
    let s = (la + lb + lc) / 2.0;
    2.0 * area2 * area2 / (s * la * lb * lc)
}
