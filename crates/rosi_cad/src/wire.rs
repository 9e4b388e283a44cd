//! The compact binary form in which the worker hands its result to the parent process.
//!
//! Little-endian; a magic and version first, then the fields of [`OcctOutput`] in order.
//! Lengths are `u64`; decoding checks every length against the bytes left.

use crate::ffi::{OcctFace, OcctMessage, OcctOutput, OcctSummary};

const MAGIC: &[u8; 8] = b"ROSICAD\0";
const VERSION: u32 = 1;

struct Writer(Vec<u8>);

impl Writer {
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn i32(&mut self, v: i32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn len(&mut self, n: usize) {
        self.u64(n as u64);
    }
    fn str(&mut self, s: &str) {
        self.len(s.len());
        self.0.extend_from_slice(s.as_bytes());
    }
}

/// Serialise a bridge result.
pub(crate) fn encode(o: &OcctOutput) -> Vec<u8> {
    let mut w = Writer(Vec::with_capacity(
        64 + 8 * (o.xyz.len() * 2) + 4 * o.abc.len() * 2,
    ));
    w.0.extend_from_slice(MAGIC);
    w.u32(VERSION);
    w.i32(o.status);
    w.str(&o.error);
    w.str(&o.version);
    let s = &o.summary;
    for v in summary_ints(s) {
        w.i32(v);
    }
    for v in summary_floats(s) {
        w.f64(v);
    }
    w.len(o.faces.len());
    for f in &o.faces {
        w.i32(f.surface_type);
        w.i32(f.reversed);
        w.i32(f.meshed);
        w.i32(f.component);
        w.f64(f.area_mm2);
    }
    w.len(o.xyz.len());
    o.xyz.iter().for_each(|&v| w.f64(v));
    w.len(o.normals.len());
    o.normals.iter().for_each(|&v| w.f64(v));
    w.len(o.abc.len());
    o.abc.iter().for_each(|&v| w.u32(v));
    w.len(o.tri_face.len());
    o.tri_face.iter().for_each(|&v| w.u32(v));
    w.len(o.messages.len());
    for m in &o.messages {
        w.i32(m.severity);
        w.i32(m.entity);
        w.str(&m.label);
        w.str(&m.text);
    }
    w.0
}

fn summary_ints(s: &OcctSummary) -> [i32; 14] {
    [
        s.roots,
        s.roots_transferred,
        s.solids,
        s.shells,
        s.closed_shells,
        s.free_faces,
        s.faces,
        s.edges,
        s.brep_components,
        s.sewn_solids,
        s.load_fails,
        s.load_warnings,
        s.transfer_fails,
        s.transfer_warnings,
    ]
}

fn summary_floats(s: &OcctSummary) -> [f64; 11] {
    [
        s.bbox_diagonal_mm,
        s.linear_deflection_mm,
        s.angular_deflection_rad,
        s.sewing_tolerance_mm,
        s.brep_area_mm2,
        s.brep_volume_mm3,
        s.t_read_s,
        s.t_transfer_s,
        s.t_heal_s,
        s.t_mesh_s,
        s.t_extract_s,
    ]
}

struct Reader<'a> {
    b: &'a [u8],
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.b.len() < n {
            return Err(format!(
                "truncated: wanted {n} bytes, {} left",
                self.b.len()
            ));
        }
        let (h, t) = self.b.split_at(n);
        self.b = t;
        Ok(h)
    }
    fn arr<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let s = self.take(N)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.arr()?))
    }
    fn i32(&mut self) -> Result<i32, String> {
        Ok(i32::from_le_bytes(self.arr()?))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.arr()?))
    }
    /// A count of items of `item_size` bytes each, checked against the bytes left.
    fn len(&mut self, item_size: usize) -> Result<usize, String> {
        let n = u64::from_le_bytes(self.arr()?);
        let n = usize::try_from(n).map_err(|_| format!("length {n} too large"))?;
        if n.saturating_mul(item_size) > self.b.len() {
            return Err(format!(
                "length {n} exceeds the {} bytes left",
                self.b.len()
            ));
        }
        Ok(n)
    }
    fn str(&mut self) -> Result<String, String> {
        let n = self.len(1)?;
        Ok(String::from_utf8_lossy(self.take(n)?).into_owned())
    }
    fn vec<T>(
        &mut self,
        size: usize,
        f: impl Fn(&mut Self) -> Result<T, String>,
    ) -> Result<Vec<T>, String> {
        let n = self.len(size)?;
        (0..n).map(|_| f(self)).collect()
    }
}

/// Deserialise what [`encode`] wrote.
pub(crate) fn decode(bytes: &[u8]) -> Result<OcctOutput, String> {
    let mut r = Reader { b: bytes };
    if r.take(MAGIC.len())
        .map_err(|_| "no result header".to_owned())?
        != MAGIC
    {
        return Err("not a worker result (bad magic)".into());
    }
    let version = r.u32()?;
    if version != VERSION {
        return Err(format!(
            "worker result version {version}, expected {VERSION} (stale worker binary?)"
        ));
    }
    let status = r.i32()?;
    let error = r.str()?;
    let version = r.str()?;
    let mut ints = [0i32; 14];
    for v in &mut ints {
        *v = r.i32()?;
    }
    let mut fl = [0f64; 11];
    for v in &mut fl {
        *v = r.f64()?;
    }
    let summary = OcctSummary {
        roots: ints[0],
        roots_transferred: ints[1],
        solids: ints[2],
        shells: ints[3],
        closed_shells: ints[4],
        free_faces: ints[5],
        faces: ints[6],
        edges: ints[7],
        brep_components: ints[8],
        sewn_solids: ints[9],
        load_fails: ints[10],
        load_warnings: ints[11],
        transfer_fails: ints[12],
        transfer_warnings: ints[13],
        bbox_diagonal_mm: fl[0],
        linear_deflection_mm: fl[1],
        angular_deflection_rad: fl[2],
        sewing_tolerance_mm: fl[3],
        brep_area_mm2: fl[4],
        brep_volume_mm3: fl[5],
        t_read_s: fl[6],
        t_transfer_s: fl[7],
        t_heal_s: fl[8],
        t_mesh_s: fl[9],
        t_extract_s: fl[10],
    };
    let faces = r.vec(24, |r| {
        Ok(OcctFace {
            surface_type: r.i32()?,
            reversed: r.i32()?,
            meshed: r.i32()?,
            component: r.i32()?,
            area_mm2: r.f64()?,
        })
    })?;
    let xyz = r.vec(8, Reader::f64)?;
    let normals = r.vec(8, Reader::f64)?;
    let abc = r.vec(4, Reader::u32)?;
    let tri_face = r.vec(4, Reader::u32)?;
    let messages = r.vec(24, |r| {
        Ok(OcctMessage {
            severity: r.i32()?,
            entity: r.i32()?,
            label: r.str()?,
            text: r.str()?,
        })
    })?;
    if !r.b.is_empty() {
        return Err(format!("{} trailing bytes", r.b.len()));
    }
    Ok(OcctOutput {
        status,
        error,
        version,
        summary,
        faces,
        xyz,
        normals,
        abc,
        tri_face,
        messages,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> OcctOutput {
        OcctOutput {
            status: 0,
            error: String::new(),
            version: "7.6.3".into(),
            summary: OcctSummary {
                roots: 2,
                faces: 1,
                brep_area_mm2: 0.5,
                t_mesh_s: 0.25,
                ..OcctSummary::default()
            },
            faces: vec![OcctFace {
                surface_type: 0,
                reversed: 1,
                meshed: 1,
                component: 0,
                area_mm2: 0.5,
            }],
            xyz: vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0],
            normals: vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0],
            abc: vec![0, 1, 2],
            tri_face: vec![0],
            messages: vec![OcctMessage {
                severity: 1,
                entity: 12,
                label: "#12".into(),
                text: "load: x".into(),
            }],
        }
    }

    #[test]
    fn round_trip() {
        let o = sample();
        assert_eq!(decode(&encode(&o)).expect("decode"), o);
    }

    #[test]
    fn every_truncation_is_an_error() {
        let bytes = encode(&sample());
        for n in 0..bytes.len() {
            assert!(decode(&bytes[..n]).is_err(), "prefix of {n} bytes decoded");
        }
    }

    #[test]
    fn bad_magic_and_version() {
        let mut bytes = encode(&sample());
        bytes[0] = b'X';
        assert!(decode(&bytes).expect_err("magic").contains("magic"));
        let mut bytes = encode(&sample());
        bytes[8] = 9;
        assert!(decode(&bytes).expect_err("version").contains("version"));
    }
}
