//! The C ABI of the OpenCASCADE bridge (`cpp/rosi_occt.h`), used only inside the worker process.

use std::ffi::{c_char, CStr};

pub(crate) const STEP: i32 = 1;
pub(crate) const IGES: i32 = 2;

/// Mirrors `RosiOcctOptions`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct OcctOptions {
    pub format: i32,
    pub linear_deflection_mm: f64,
    pub relative_linear_deflection: f64,
    pub angular_deflection_rad: f64,
    pub sewing_tolerance_mm: f64,
    pub relative_sewing_tolerance: f64,
    pub sew: i32,
    pub parallel: i32,
}

/// Mirrors `RosiOcctSummary`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct OcctSummary {
    pub roots: i32,
    pub roots_transferred: i32,
    pub solids: i32,
    pub shells: i32,
    pub closed_shells: i32,
    pub free_faces: i32,
    pub faces: i32,
    pub edges: i32,
    pub brep_components: i32,
    pub sewn_solids: i32,
    pub load_fails: i32,
    pub load_warnings: i32,
    pub transfer_fails: i32,
    pub transfer_warnings: i32,
    pub bbox_diagonal_mm: f64,
    pub linear_deflection_mm: f64,
    pub angular_deflection_rad: f64,
    pub sewing_tolerance_mm: f64,
    pub brep_area_mm2: f64,
    pub brep_volume_mm3: f64,
    pub t_read_s: f64,
    pub t_transfer_s: f64,
    pub t_heal_s: f64,
    pub t_mesh_s: f64,
    pub t_extract_s: f64,
}

/// Mirrors `RosiOcctFace`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct OcctFace {
    pub surface_type: i32,
    pub reversed: i32,
    pub meshed: i32,
    pub component: i32,
    pub area_mm2: f64,
}

#[repr(C)]
pub(crate) struct OcctResult {
    _private: [u8; 0],
}

extern "C" {
    fn rosi_occt_import(path_utf8: *const c_char, opts: *const OcctOptions) -> *mut OcctResult;
    fn rosi_occt_free(r: *mut OcctResult);
    fn rosi_occt_status(r: *const OcctResult) -> i32;
    fn rosi_occt_error(r: *const OcctResult) -> *const c_char;
    fn rosi_occt_summary(r: *const OcctResult) -> *const OcctSummary;
    fn rosi_occt_faces(r: *const OcctResult, faces: *mut *const OcctFace) -> usize;
    fn rosi_occt_nodes(
        r: *const OcctResult,
        xyz: *mut *const f64,
        normals: *mut *const f64,
    ) -> usize;
    fn rosi_occt_triangles(
        r: *const OcctResult,
        abc: *mut *const u32,
        face: *mut *const u32,
    ) -> usize;
    fn rosi_occt_message_count(r: *const OcctResult) -> usize;
    fn rosi_occt_message(
        r: *const OcctResult,
        i: usize,
        severity: *mut i32,
        entity: *mut i32,
        label: *mut *const c_char,
        text: *mut *const c_char,
    ) -> i32;
    fn rosi_occt_version() -> *const c_char;
    fn rosi_occt_worker_init();
}

/// Tie the worker process's life to its parent's (Linux); see `rosi_occt_worker_init`.
pub(crate) fn worker_init() {
    // SAFETY: no arguments; only process-level settings.
    unsafe { rosi_occt_worker_init() }
}

/// One message of the reader, as the bridge reports it.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct OcctMessage {
    pub severity: i32,
    pub entity: i32,
    pub label: String,
    pub text: String,
}

/// Everything the bridge returns, copied into Rust memory.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct OcctOutput {
    pub status: i32,
    pub error: String,
    pub version: String,
    pub summary: OcctSummary,
    pub faces: Vec<OcctFace>,
    pub xyz: Vec<f64>,
    pub normals: Vec<f64>,
    pub abc: Vec<u32>,
    pub tri_face: Vec<u32>,
    pub messages: Vec<OcctMessage>,
}

fn string_of(p: *const c_char) -> String {
    if p.is_null() {
        return String::new();
    }
    // SAFETY: the bridge returns NUL-terminated strings that live as long as the result.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// A copy of `len` items at `p` (empty for a null pointer).
///
/// # Safety
/// `p` must be null or point to `len` initialised items.
unsafe fn copy_slice<T: Copy>(p: *const T, len: usize) -> Vec<T> {
    if p.is_null() || len == 0 {
        return Vec::new();
    }
    // SAFETY: guaranteed by the caller.
    unsafe { std::slice::from_raw_parts(p, len) }.to_vec()
}

/// Run the bridge on `path`. Never unwinds; OCCT failures come back in `status`/`error`.
pub(crate) fn import(path: &str, opts: &OcctOptions) -> OcctOutput {
    let Ok(cpath) = std::ffi::CString::new(path) else {
        return OcctOutput {
            status: 7,
            error: "the path contains a NUL byte".into(),
            ..OcctOutput::default()
        };
    };
    // SAFETY: both pointers are valid for the call; the bridge catches every C++ exception.
    let r = unsafe { rosi_occt_import(cpath.as_ptr(), opts) };
    if r.is_null() {
        return OcctOutput {
            status: 6,
            error: "out of memory in the OpenCASCADE bridge".into(),
            ..OcctOutput::default()
        };
    }
    // SAFETY: `r` is a valid result until `rosi_occt_free`; every array pointer returned by the
    // accessors is valid for the length they return.
    let out = unsafe {
        let summary_ptr = rosi_occt_summary(r);
        let summary = if summary_ptr.is_null() {
            OcctSummary::default()
        } else {
            *summary_ptr
        };
        let mut faces_ptr = std::ptr::null();
        let nf = rosi_occt_faces(r, &mut faces_ptr);
        let (mut xyz, mut nrm) = (std::ptr::null(), std::ptr::null());
        let nn = rosi_occt_nodes(r, &mut xyz, &mut nrm);
        let (mut abc, mut tf) = (std::ptr::null(), std::ptr::null());
        let nt = rosi_occt_triangles(r, &mut abc, &mut tf);
        let nm = rosi_occt_message_count(r);
        let mut messages = Vec::with_capacity(nm);
        for i in 0..nm {
            let (mut sev, mut ent) = (0, -1);
            let (mut label, mut text) = (std::ptr::null(), std::ptr::null());
            if rosi_occt_message(r, i, &mut sev, &mut ent, &mut label, &mut text) != 0 {
                messages.push(OcctMessage {
                    severity: sev,
                    entity: ent,
                    label: string_of(label),
                    text: string_of(text),
                });
            }
        }
        OcctOutput {
            status: rosi_occt_status(r),
            error: string_of(rosi_occt_error(r)),
            version: string_of(rosi_occt_version()),
            summary,
            faces: copy_slice(faces_ptr, nf),
            xyz: copy_slice(xyz, 3 * nn),
            normals: copy_slice(nrm, 3 * nn),
            abc: copy_slice(abc, 3 * nt),
            tri_face: copy_slice(tf, nt),
            messages,
        }
    };
    // SAFETY: `r` came from `rosi_occt_import` and is freed once.
    unsafe { rosi_occt_free(r) };
    out
}
