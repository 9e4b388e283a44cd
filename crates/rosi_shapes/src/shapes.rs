//! The generators of the seven built-in shapes.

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

/// CAD faces: 0 bottom, 1 rim, 2 rounded top edge, 3 top of the disc, 4 dome.
pub(crate) fn demonstrator(target: usize) -> TriMesh {
    let r = dims::DEMONSTRATOR_DIAMETER / 2.0;
    let t = dims::DEMONSTRATOR_DISC_THICKNESS;
    let f = dims::DEMONSTRATOR_EDGE_RADIUS;
    let a = dims::DEMONSTRATOR_DOME_DIAMETER / 2.0;
    let hd = dims::DEMONSTRATOR_DOME_HEIGHT;
    let rho = cap_sphere_radius(a, hd);
    let zc = t + hd - rho;
    let line = |a: [f64; 2], b: [f64; 2], cad: u32| Piece {
        seg: Seg::Line { a, b },
        cad,
    };
    let profile = Profile {
        pieces: vec![
            line([0.0, 0.0], [r, 0.0], 0),
            line([r, 0.0], [r, t - f], 1),
            Piece {
                seg: Seg::Arc {
                    c: [r - f, t - f],
                    r: f,
                    a0: 0.0,
                    a1: FRAC_PI_2,
                },
                cad: 2,
            },
            line([r - f, t], [a, t], 3),
            Piece {
                seg: Seg::Arc {
                    c: [0.0, zc],
                    r: rho,
                    a0: (t - zc).atan2(a),
                    a1: FRAC_PI_2,
                },
                cad: 4,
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

/// Subdivisions per axis: the combination of `n` and `n + 1` whose triangle count
/// `4 (nx ny + ny nz + nz nx)` is closest to `target`.
fn cube_subdivisions(target: usize) -> [u32; 3] {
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
    let n = ((t / 12.0).sqrt().floor() as u32).max(1);
    let count = |d: [u32; 3]| 4 * (d[0] * d[1] + d[1] * d[2] + d[2] * d[0]) as usize;
    // Candidates in increasing size; z gets the extra segment first, then y, then x.
    [
        [n, n, n],
        [n, n, n + 1],
        [n, n + 1, n + 1],
        [n + 1, n + 1, n + 1],
    ]
    .into_iter()
    .min_by_key(|&d| count(d).abs_diff(target))
    .unwrap_or([n, n, n])
}

/// A structured grid per face (`nx × ny × nz` lattice); CAD faces `2·axis + (1 on the + side)`:
/// 0 −x, 1 +x, 2 −y, 3 +y, 4 bottom, 5 top.
pub(crate) fn cube(target: usize) -> TriMesh {
    let n = cube_subdivisions(target);
    let e = dims::CUBE_EDGE;
    let nf = n.map(f64::from);
    let mut b = Builder::with_capacity(4 * (n[0] * n[1] + n[1] * n[2] + n[2] * n[0]) as usize);
    let mut ids: HashMap<[u32; 3], u32> = HashMap::new();
    let mut vid = |b: &mut Builder, l: [u32; 3]| -> u32 {
        *ids.entry(l).or_insert_with(|| {
            let c = [0, 1, 2].map(|k| f64::from(l[k]) / nf[k]);
            b.vertex(Point3::new((c[0] - 0.5) * e, (c[1] - 0.5) * e, c[2] * e))
        })
    };
    for d in 0..3 {
        for (side, fixed) in [(0u32, 0u32), (1, n[d])] {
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
            let (nu, nv) = (n[au], n[av]);
            for v in 0..nv {
                for u in 0..nu {
                    let q = [lat(u, v), lat(u + 1, v), lat(u + 1, v + 1), lat(u, v + 1)]
                        .map(|l| vid(&mut b, l));
                    b.quad(q, (u + v) % 2 == 1, cad);
                    if v == 0 {
                        b.feature(q[0], q[1]);
                    }
                    if v + 1 == nv {
                        b.feature(q[3], q[2]);
                    }
                    if u == 0 {
                        b.feature(q[0], q[3]);
                    }
                    if u + 1 == nu {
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

/// The blade's grid: `ns` quads along the span, `nt` across the chord.
fn blade_grid(h: f64) -> (u32, u32) {
    // The root section's arc length bounds the chord's (a parabola of 12 % camber is about
    // 4 % longer than its chord).
    let arc = dims::BLADE_ROOT_CHORD * 1.04;
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "small, ≥ 0"
    )]
    let count = |l: f64| ((l / h).round() as u32).max(2);
    (count(dims::BLADE_SPAN), count(arc))
}

/// A grid of quads over (span, chord) with alternating diagonals, normals up. One CAD face.
pub(crate) fn blade(target: usize) -> TriMesh {
    #[expect(
        clippy::cast_precision_loss,
        reason = "triangle counts are far below 2⁵²"
    )]
    let t = target.max(1) as f64;
    let area = dims::BLADE_SPAN * 0.5 * (dims::BLADE_ROOT_CHORD + dims::BLADE_TIP_CHORD);
    let h0 = (2.0 * area / t).sqrt();
    let h = choose_spacing(target, h0, |h| {
        let (ns, nt) = blade_grid(h);
        2 * ns as usize * nt as usize
    });
    let (ns, nt) = blade_grid(h);
    let lift = dims::blade_lift();
    let mut b = Builder::with_capacity(2 * ns as usize * nt as usize);
    let ids: Vec<Vec<u32>> = (0..=ns)
        .map(|i| {
            (0..=nt)
                .map(|j| {
                    let [x, y, z] = dims::blade_point(
                        f64::from(i) / f64::from(ns),
                        f64::from(j) / f64::from(nt),
                    );
                    b.vertex(Point3::new(x, y, z + lift))
                })
                .collect()
        })
        .collect();
    for i in 0..ns as usize {
        for j in 0..nt as usize {
            // x along the span and y along the chord: counter-clockwise seen from above.
            let v = [ids[i][j], ids[i + 1][j], ids[i + 1][j + 1], ids[i][j + 1]];
            b.quad(v, (i + j) % 2 == 1, 0);
        }
    }
    b.finish()
}

/// Side of the square blocks the plate is laid out in (a hole sits in the middle of a block).
const PLATE_BLOCK: f64 = 0.100;

/// `total` segments spread over `blocks` blocks as evenly as possible, at least `min` each.
fn spread(total: u32, blocks: u32, min: u32) -> Vec<u32> {
    let total = total.max(min * blocks);
    (0..blocks)
        .map(|b| total * (b + 1) / blocks - total * b / blocks)
        .collect()
}

struct PlatePlan {
    /// Segments along x of each block column, along y of each block row.
    cols: Vec<u32>,
    rows: Vec<u32>,
    /// The block (column, row) of each hole.
    hole_block: Vec<(usize, usize)>,
    /// Radial layers of each hole's O-grid.
    layers: Vec<u32>,
    /// Layers of the side walls.
    wall: u32,
}

impl PlatePlan {
    fn new(h: f64) -> Self {
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "5 × 3"
        )]
        let (bx, by) = (
            (dims::PLATE_LENGTH / PLATE_BLOCK).round() as u32,
            (dims::PLATE_WIDTH / PLATE_BLOCK).round() as u32,
        );
        let segs = |len: f64| -> u32 {
            #[expect(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                reason = "≥ 0"
            )]
            let n = (len / h).round().min(1e6) as u32;
            n
        };
        let cols = spread(segs(dims::PLATE_LENGTH), bx, 2);
        let rows = spread(segs(dims::PLATE_WIDTH), by, 2);
        let (x0, y0) = (-dims::PLATE_LENGTH / 2.0, -dims::PLATE_WIDTH / 2.0);
        let hole_block: Vec<(usize, usize)> = dims::PLATE_HOLES
            .iter()
            .map(|&(cx, cy, _)| {
                #[expect(
                    clippy::cast_possible_truncation,
                    clippy::cast_sign_loss,
                    reason = "≥ 0"
                )]
                let b = (
                    ((cx - x0) / PLATE_BLOCK).floor() as usize,
                    ((cy - y0) / PLATE_BLOCK).floor() as usize,
                );
                b
            })
            .collect();
        let layers = dims::PLATE_HOLES
            .iter()
            .zip(&hole_block)
            .map(|(&(_, _, d), &(bi, bj))| {
                let rh = d / 2.0;
                let per = f64::from(2 * cols[bi] + 2 * rows[bj]);
                // Mean distance from the block centre to its border: (4/π)·ln(1+√2)·B/2.
                let dist = 1.122_18 * PLATE_BLOCK / 2.0 - rh;
                let spacing = (TAU * rh / per + 4.0 * PLATE_BLOCK / per) / 2.0;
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
        let wall = ((dims::PLATE_THICKNESS / h).round().min(1e6) as u32).max(1);
        Self {
            cols,
            rows,
            hole_block,
            layers,
            wall,
        }
    }

    fn perimeter(&self, hole: usize) -> usize {
        let (bi, bj) = self.hole_block[hole];
        2 * (self.cols[bi] + self.rows[bj]) as usize
    }

    fn count(&self) -> usize {
        let mut face = 0;
        for (bj, &r) in self.rows.iter().enumerate() {
            for (bi, &c) in self.cols.iter().enumerate() {
                if !self.hole_block.contains(&(bi, bj)) {
                    face += 2 * c as usize * r as usize;
                }
            }
        }
        let holes = self.layers.len();
        face += (0..holes)
            .map(|h| 2 * self.perimeter(h) * self.layers[h] as usize)
            .sum::<usize>();
        let outline: u32 = 2 * (self.cols.iter().sum::<u32>() + self.rows.iter().sum::<u32>());
        let rims: usize = (0..holes).map(|h| self.perimeter(h)).sum();
        2 * face + 2 * self.wall as usize * (outline as usize + rims)
    }
}

/// Lattice coordinates of the block borders and their subdivisions along one axis.
fn lattice_axis(start: f64, segs: &[u32]) -> (Vec<f64>, Vec<u32>) {
    let mut xs = Vec::new();
    let mut offsets = vec![0u32];
    let mut b0 = start;
    for &n in segs {
        for t in 0..n {
            xs.push(b0 + PLATE_BLOCK * f64::from(t) / f64::from(n));
        }
        b0 += PLATE_BLOCK;
        offsets.push(offsets[offsets.len() - 1] + n);
    }
    xs.push(b0);
    (xs, offsets)
}

/// A 2-D triangle mesh of the top face, lifted to the bottom (z = 0) and top (z = thickness)
/// and joined by walls around the outline and each hole. The top face is a lattice of blocks
/// (one per 100 mm square); a block with a hole is an O-grid between the hole's circle and the
/// block border. CAD faces: 0 top, 1 bottom, 2 side at −y, 3 at +x, 4 at +y, 5 at −x, 6.. the
/// hole walls in [`dims::PLATE_HOLES`] order.
pub(crate) fn plate_holes(target: usize) -> TriMesh {
    #[expect(
        clippy::cast_precision_loss,
        reason = "triangle counts are far below 2⁵²"
    )]
    let h0 = (4.0 * dims::PLATE_LENGTH * dims::PLATE_WIDTH / target.max(1) as f64).sqrt();
    let h = choose_spacing(target, h0, |h| PlatePlan::new(h).count());
    let plan = PlatePlan::new(h);
    let (xs, ci0) = lattice_axis(-dims::PLATE_LENGTH / 2.0, &plan.cols);
    let (ys, rj0) = lattice_axis(-dims::PLATE_WIDTH / 2.0, &plan.rows);
    let (nx, ny) = (ci0[plan.cols.len()], rj0[plan.rows.len()]);

    // 2-D vertices: lattice points on demand, then the O-grid interiors.
    let mut xy: Vec<[f64; 2]> = Vec::new();
    let mut lattice: Vec<Option<u32>> = vec![None; ((nx + 1) * (ny + 1)) as usize];
    let mut lat = |xy: &mut Vec<[f64; 2]>, i: u32, j: u32| -> u32 {
        let k = (j * (nx + 1) + i) as usize;
        *lattice[k].get_or_insert_with(|| {
            let id = u32::try_from(xy.len()).expect("plate exceeds u32 vertices (bug)");
            xy.push([xs[i as usize], ys[j as usize]]);
            id
        })
    };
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
    for bj in 0..plan.rows.len() {
        for bi in 0..plan.cols.len() {
            if plan.hole_block.contains(&(bi, bj)) {
                continue;
            }
            for j in rj0[bj]..rj0[bj + 1] {
                for i in ci0[bi]..ci0[bi + 1] {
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
        let (bi, bj) = plan.hole_block[h];
        let (i0, i1, j0, j1) = (ci0[bi], ci0[bi + 1], rj0[bj], rj0[bj + 1]);
        let (c, r) = (plan.cols[bi], plan.rows[bj]);
        let m = plan.layers[h];
        // The block border counter-clockwise from its lower-left corner, each point with the
        // angle of its circle partner (each side spans a quarter turn, evenly divided).
        let mut border: Vec<(u32, f64)> = Vec::with_capacity(plan.perimeter(h));
        let quarter = |side: f64, t: u32, n: u32| {
            -0.75 * PI + FRAC_PI_2 * (side + f64::from(t) / f64::from(n))
        };
        border.extend((0..c).map(|t| (lat(&mut xy, i0 + t, j0), quarter(0.0, t, c))));
        border.extend((0..r).map(|t| (lat(&mut xy, i1, j0 + t), quarter(1.0, t, r))));
        border.extend((0..c).map(|t| (lat(&mut xy, i1 - t, j1), quarter(2.0, t, c))));
        border.extend((0..r).map(|t| (lat(&mut xy, i0, j1 - t), quarter(3.0, t, r))));
        let mut rings: Vec<Vec<u32>> = Vec::with_capacity(m as usize + 1);
        for l in 0..m {
            let s = f64::from(l) / f64::from(m);
            let ring = border
                .iter()
                .map(|&(q, th)| {
                    let c = [cx + d / 2.0 * th.cos(), cy + d / 2.0 * th.sin()];
                    let q = xy[q as usize];
                    let id = u32::try_from(xy.len()).expect("plate exceeds u32 vertices (bug)");
                    xy.push([c[0] + s * (q[0] - c[0]), c[1] + s * (q[1] - c[1])]);
                    id
                })
                .collect();
            rings.push(ring);
        }
        rings.push(border.iter().map(|b| b.0).collect());
        let k4 = border.len();
        for l in 0..m as usize {
            for k in 0..k4 {
                let k1 = (k + 1) % k4;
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
