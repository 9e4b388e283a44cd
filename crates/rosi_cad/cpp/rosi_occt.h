/* C ABI of the RoSi3D OpenCASCADE bridge (rosi_occt.cpp). Mirrored in src/ffi.rs.
 * No C++ exception crosses this boundary: every entry point catches Standard_Failure,
 * std::exception and anything else, and reports it as status ROSI_OCCT_EXCEPTION. */
#ifndef ROSI_OCCT_H
#define ROSI_OCCT_H
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

enum {
  ROSI_OCCT_OK = 0,
  ROSI_OCCT_CANNOT_OPEN = 1,     /* file missing or unreadable */
  ROSI_OCCT_PARSE_FAILED = 2,    /* the reader rejected the file */
  ROSI_OCCT_NO_ROOTS = 3,        /* parsed, but no transferable root */
  ROSI_OCCT_TRANSFER_EMPTY = 4,  /* roots transferred to nothing */
  ROSI_OCCT_NO_FACES = 5,        /* only wireframe/points: nothing to mesh */
  ROSI_OCCT_EXCEPTION = 6,       /* OCCT threw (or a signal was turned into an exception) */
  ROSI_OCCT_BAD_ARGUMENT = 7
};

enum { ROSI_OCCT_STEP = 1, ROSI_OCCT_IGES = 2 };

typedef struct RosiOcctOptions {
  int32_t format;                  /* ROSI_OCCT_STEP or ROSI_OCCT_IGES */
  double linear_deflection_mm;     /* > 0: absolute; else relative_linear_deflection * bbox diagonal */
  double relative_linear_deflection;
  double angular_deflection_rad;
  double sewing_tolerance_mm;      /* > 0: absolute; else relative_sewing_tolerance * bbox diagonal */
  double relative_sewing_tolerance;
  int32_t sew;                     /* sew faces that are not part of a solid */
  int32_t parallel;                /* mesh faces in parallel */
} RosiOcctOptions;

typedef struct RosiOcctSummary {
  int32_t roots;            /* roots for transfer */
  int32_t roots_transferred;
  int32_t solids;           /* after healing/sewing */
  int32_t shells;
  int32_t closed_shells;
  int32_t free_faces;       /* faces in no shell */
  int32_t faces;
  int32_t edges;
  int32_t brep_components;  /* groups of faces connected through shared edges */
  int32_t sewn_solids;      /* closed shells made into solids by sewing */
  int32_t load_fails, load_warnings, transfer_fails, transfer_warnings;
  double bbox_diagonal_mm;
  double linear_deflection_mm, angular_deflection_rad, sewing_tolerance_mm;
  double brep_area_mm2, brep_volume_mm3;
  double t_read_s, t_transfer_s, t_heal_s, t_mesh_s, t_extract_s;
} RosiOcctSummary;

typedef struct RosiOcctFace {
  int32_t surface_type;     /* GeomAbs_SurfaceType */
  int32_t reversed;
  int32_t meshed;           /* 0: no triangulation */
  int32_t component;        /* index into brep_components */
  double area_mm2;
} RosiOcctFace;

enum { ROSI_OCCT_INFO = 0, ROSI_OCCT_WARNING = 1, ROSI_OCCT_FAIL = 2 };

typedef struct RosiOcctResult RosiOcctResult;

/* Never returns NULL except when out of memory. Free with rosi_occt_free. */
RosiOcctResult* rosi_occt_import(const char* path_utf8, const RosiOcctOptions* opts);
void rosi_occt_free(RosiOcctResult* r);
int32_t rosi_occt_status(const RosiOcctResult* r);
const char* rosi_occt_error(const RosiOcctResult* r);
const RosiOcctSummary* rosi_occt_summary(const RosiOcctResult* r);
size_t rosi_occt_faces(const RosiOcctResult* r, const RosiOcctFace** faces);
/* xyz triples in mm; normals xyz (zero where the surface has none) */
size_t rosi_occt_nodes(const RosiOcctResult* r, const double** xyz, const double** normals);
/* triangles: 3 node indices each (0-based, outward winding) and one face index each */
size_t rosi_occt_triangles(const RosiOcctResult* r, const uint32_t** abc, const uint32_t** face);
size_t rosi_occt_message_count(const RosiOcctResult* r);
/* severity, entity number (-1 when none), entity label ("" when none), text */
int32_t rosi_occt_message(const RosiOcctResult* r, size_t i, int32_t* severity, int32_t* entity,
                          const char** label, const char** text);
/* Call once at the start of a worker process: on Linux the worker is killed when its parent
 * dies (no orphaned OCCT runs after the caller is gone). */
void rosi_occt_worker_init(void);
/* OCCT version string, e.g. "7.6.3" */
const char* rosi_occt_version(void);

#ifdef __cplusplus
}
#endif
#endif
