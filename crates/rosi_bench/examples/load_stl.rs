//! Timing helper for `benches/compare/mesh_load.sh`.
//!
//! - `load_stl generate OUT.stl [TRIANGLES]` writes the benchmark torus (default 1M triangles);
//! - `load_stl time FILE [RUNS]` reads + welds + builds the topology `RUNS` times (default 5)
//!   and prints one JSON line with the per-run seconds and the median.

#[path = "../benches/support/torus.rs"]
mod torus;

use std::path::Path;
use std::time::Instant;

use rosi_core::mesh::Topology;
use rosi_io::mesh::{read_mesh_path, ReadOptions};

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

#[expect(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "a command-line timing tool"
)]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("generate") if args.len() >= 2 => {
            let n = args
                .get(2)
                .map(|s| s.parse())
                .transpose()?
                .unwrap_or(1_000_000);
            let got = torus::write_torus_stl(Path::new(&args[1]), n)?;
            println!("{{\"triangles\": {got}}}");
        }
        Some("time") if args.len() >= 2 => {
            let runs: usize = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(5);
            let path = Path::new(&args[1]);
            let opts = ReadOptions::default();
            let (mut total, mut read, mut soup) = (Vec::new(), Vec::new(), Vec::new());
            let soup_opts = ReadOptions::default().with_weld(false);
            let (mut faces, mut vertices, mut edges) = (0, 0, 0);
            for _ in 0..runs.max(1) {
                let t = Instant::now();
                drop(read_mesh_path(path, &soup_opts)?);
                soup.push(t.elapsed().as_secs_f64());
                let t0 = Instant::now();
                let mesh = read_mesh_path(path, &opts)?;
                let t1 = Instant::now();
                let topo = Topology::build(&mesh);
                let t2 = Instant::now();
                read.push((t1 - t0).as_secs_f64());
                total.push((t2 - t0).as_secs_f64());
                (faces, vertices, edges) =
                    (mesh.face_count(), mesh.vertex_count(), topo.edge_count());
            }
            println!(
                "{{\"faces\": {faces}, \"vertices\": {vertices}, \"edges\": {edges}, \"runs_s\": {total:?}, \
                 \"median_read_s\": {:.4}, \"median_read_weld_s\": {:.4}, \"median_s\": {:.4}}}",
                median(&mut soup),
                median(&mut read),
                median(&mut total)
            );
        }
        _ => {
            eprintln!("usage: load_stl generate OUT.stl [TRIANGLES] | load_stl time FILE [RUNS]");
            std::process::exit(2);
        }
    }
    Ok(())
}
