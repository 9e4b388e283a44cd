// Thin OpenCASCADE bridge for RoSi3D: read STEP/IGES, heal, sew, orient, mesh, extract.
// Everything stays in OCCT's millimetres; the Rust side converts to metres.
// C ABI only (rosi_occt.h); every exception is caught at the boundary.
#include "rosi_occt.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <cmath>
#include <cstring>
#include <exception>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#ifdef __linux__
#include <signal.h>
#include <sys/prctl.h>
#endif

#include <BRepAdaptor_Surface.hxx>
#include <BRepBndLib.hxx>
#include <BRepBuilderAPI_MakeSolid.hxx>
#include <BRepBuilderAPI_Sewing.hxx>
#include <BRepGProp.hxx>
#include <BRepLProp_SLProps.hxx>
#include <BRepLib.hxx>
#include <BRepMesh_IncrementalMesh.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <Bnd_Box.hxx>
#include <GProp_GProps.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <IGESControl_Reader.hxx>
#include <Interface_Check.hxx>
#include <Interface_CheckIterator.hxx>
#include <Interface_InterfaceModel.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_Printer.hxx>
#include <OSD.hxx>
#include <Poly_Triangulation.hxx>
#include <STEPControl_Reader.hxx>
#include <Standard_ErrorHandler.hxx>
#include <Standard_Failure.hxx>
#include <Standard_Version.hxx>
#include <TCollection_HAsciiString.hxx>
#include <TopAbs.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedDataMapOfShapeListOfShape.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopTools_ListOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Shell.hxx>
#include <TopoDS_Solid.hxx>
#include <Transfer_TransientProcess.hxx>
#include <XSControl_TransferReader.hxx>
#include <XSControl_WorkSession.hxx>
#include <gp_Pnt.hxx>
#include <gp_Trsf.hxx>

namespace {

struct BridgeMessage {
  int32_t severity;
  int32_t entity;
  std::string label;
  std::string text;
};

}  // namespace

struct RosiOcctResult {
  int32_t status = ROSI_OCCT_OK;
  std::string error;
  RosiOcctSummary summary{};
  std::vector<RosiOcctFace> faces;
  std::vector<double> xyz;
  std::vector<double> normals;
  std::vector<uint32_t> abc;
  std::vector<uint32_t> tri_face;
  std::vector<BridgeMessage> messages;
};

namespace {

constexpr size_t kMaxMessages = 500;

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void add_message(RosiOcctResult& r, int32_t severity, int32_t entity, std::string label,
                 std::string text) {
  if (r.messages.size() < kMaxMessages) {
    r.messages.push_back(BridgeMessage{severity, entity, std::move(label), std::move(text)});
  }
}

// Append the fails and warnings of a check list; returns (fails, warnings) counts.
void collect_checks(RosiOcctResult& r, const Interface_CheckIterator& checks,
                    const Handle(Interface_InterfaceModel) & model, const char* phase,
                    int32_t& fails, int32_t& warnings) {
  for (checks.Start(); checks.More(); checks.Next()) {
    const Handle(Interface_Check)& ch = checks.Value();
    if (ch.IsNull()) continue;
    int32_t num = checks.Number();
    std::string label;
    if (!model.IsNull()) {
      Handle(Standard_Transient) ent = ch->Entity();
      if (ent.IsNull() && num > 0 && num <= model->NbEntities()) ent = model->Value(num);
      if (!ent.IsNull()) {
        Handle(TCollection_HAsciiString) s = model->StringLabel(ent);
        if (!s.IsNull()) label = s->ToCString();
      }
    }
    for (int i = 1; i <= ch->NbFails(); ++i) {
      ++fails;
      add_message(r, ROSI_OCCT_FAIL, num > 0 ? num : -1, label,
                  std::string(phase) + ": " + ch->CFail(i, Standard_True));
    }
    for (int i = 1; i <= ch->NbWarnings(); ++i) {
      ++warnings;
      add_message(r, ROSI_OCCT_WARNING, num > 0 ? num : -1, label,
                  std::string(phase) + ": " + ch->CWarning(i, Standard_True));
    }
  }
}

double bbox_diagonal(const TopoDS_Shape& shape) {
  Bnd_Box box;
  BRepBndLib::Add(shape, box, Standard_False);
  if (box.IsVoid()) return 0.0;
  double x0, y0, z0, x1, y1, z1;
  box.Get(x0, y0, z0, x1, y1, z1);
  return std::sqrt((x1 - x0) * (x1 - x0) + (y1 - y0) * (y1 - y0) + (z1 - z0) * (z1 - z0));
}

bool file_readable(const char* path) {
  std::ifstream f(path, std::ios::binary);
  return f.good();
}

// Read and transfer; returns the transferred shape (null on failure, status set).
TopoDS_Shape read_and_transfer(RosiOcctResult& r, const char* path, int32_t format) {
  std::unique_ptr<XSControl_Reader> reader;
  if (format == ROSI_OCCT_STEP) {
    reader.reset(new STEPControl_Reader());
  } else {
    reader.reset(new IGESControl_Reader());
  }
  RosiOcctSummary& s = r.summary;
  auto t0 = Clock::now();
  IFSelect_ReturnStatus st = reader->ReadFile(path);
  s.t_read_s = seconds_since(t0);
  Handle(Interface_InterfaceModel) model = reader->Model();
  if (!reader->WS().IsNull() && !model.IsNull()) {
    collect_checks(r, reader->WS()->ModelCheckList(), model, "load", s.load_fails,
                   s.load_warnings);
  }
  if (st != IFSelect_RetDone) {
    r.status = ROSI_OCCT_PARSE_FAILED;
    r.error = std::string("the ") + (format == ROSI_OCCT_STEP ? "STEP" : "IGES") +
              " reader rejected the file (status " +
              (st == IFSelect_RetVoid    ? "void: nothing recognised"
               : st == IFSelect_RetError ? "error"
               : st == IFSelect_RetFail  ? "fail"
                                         : "stop") +
              ", " + std::to_string(s.load_fails) + " load fails)";
    return TopoDS_Shape();
  }
  t0 = Clock::now();
  s.roots = reader->NbRootsForTransfer();
  if (s.roots <= 0) {
    r.status = ROSI_OCCT_NO_ROOTS;
    r.error = "the file parsed but has no transferable root entity";
    return TopoDS_Shape();
  }
  s.roots_transferred = reader->TransferRoots();
  Handle(Transfer_TransientProcess) tp = reader->WS()->TransferReader()->TransientProcess();
  if (!tp.IsNull()) {
    collect_checks(r, tp->CheckList(Standard_False), model, "transfer", s.transfer_fails,
                   s.transfer_warnings);
  }
  TopoDS_Shape shape = reader->OneShape();
  s.t_transfer_s = seconds_since(t0);
  if (s.roots_transferred <= 0 || shape.IsNull()) {
    r.status = ROSI_OCCT_TRANSFER_EMPTY;
    r.error = std::to_string(s.roots) + " root(s) transferred to no shape";
    return TopoDS_Shape();
  }
  return shape;
}

// Keep solids as they are (re-oriented outward when they have one shell); sew every face outside
// a solid, turn closed sewn shells into outward solids, keep open shells and free faces.
TopoDS_Shape heal(RosiOcctResult& r, const TopoDS_Shape& shape, const RosiOcctOptions& o,
                  double diag) {
  RosiOcctSummary& s = r.summary;
  BRep_Builder builder;
  TopoDS_Compound out;
  builder.MakeCompound(out);

  TopTools_IndexedMapOfShape in_solids;
  for (TopExp_Explorer ex(shape, TopAbs_SOLID); ex.More(); ex.Next()) {
    TopoDS_Solid solid = TopoDS::Solid(ex.Current());
    int nshells = 0;
    for (TopExp_Explorer sh(solid, TopAbs_SHELL); sh.More(); sh.Next()) ++nshells;
    if (nshells == 1) {
      TopoDS_Solid oriented = solid;
      try {
        OCC_CATCH_SIGNALS
        BRepLib::OrientClosedSolid(oriented);
      } catch (const Standard_Failure& e) {
        add_message(r, ROSI_OCCT_WARNING, -1, "",
                    std::string("orienting a solid failed: ") + e.GetMessageString());
        oriented = solid;
      }
      builder.Add(out, oriented);
    } else {
      builder.Add(out, solid);
    }
    TopExp::MapShapes(solid, TopAbs_FACE, in_solids);
  }

  std::vector<TopoDS_Face> loose;
  for (TopExp_Explorer ex(shape, TopAbs_FACE); ex.More(); ex.Next()) {
    if (!in_solids.Contains(ex.Current())) loose.push_back(TopoDS::Face(ex.Current()));
  }
  double tol = o.sewing_tolerance_mm > 0 ? o.sewing_tolerance_mm
                                         : o.relative_sewing_tolerance * diag;
  s.sewing_tolerance_mm = tol;
  if (loose.empty()) return out;

  TopoDS_Shape rest;
  if (o.sew && tol > 0) {
    BRepBuilderAPI_Sewing sewing(tol);
    for (const TopoDS_Face& f : loose) sewing.Add(f);
    sewing.Perform();
    rest = sewing.SewedShape();
    if (sewing.NbFreeEdges() > 0) {
      add_message(r, ROSI_OCCT_INFO, -1, "",
                  "sewing left " + std::to_string(sewing.NbFreeEdges()) +
                      " free edge(s) (open surface borders)");
    }
    if (sewing.NbMultipleEdges() > 0) {
      add_message(r, ROSI_OCCT_WARNING, -1, "",
                  "sewing found " + std::to_string(sewing.NbMultipleEdges()) +
                      " edge(s) shared by more than two faces");
    }
  } else {
    TopoDS_Compound c;
    builder.MakeCompound(c);
    for (const TopoDS_Face& f : loose) builder.Add(c, f);
    rest = c;
  }
  if (rest.IsNull()) return out;

  TopTools_IndexedMapOfShape in_shells;
  for (TopExp_Explorer ex(rest, TopAbs_SHELL); ex.More(); ex.Next()) {
    TopoDS_Shell shell = TopoDS::Shell(ex.Current());
    TopExp::MapShapes(shell, TopAbs_FACE, in_shells);
    bool closed = false;
    try {
      OCC_CATCH_SIGNALS
      closed = BRep_Tool::IsClosed(shell);
    } catch (const Standard_Failure&) {
      closed = false;
    }
    if (closed) {
      try {
        OCC_CATCH_SIGNALS
        BRepBuilderAPI_MakeSolid mk(shell);
        if (mk.IsDone()) {
          TopoDS_Solid solid = mk.Solid();
          BRepLib::OrientClosedSolid(solid);
          builder.Add(out, solid);
          ++s.sewn_solids;
          continue;
        }
      } catch (const Standard_Failure& e) {
        add_message(r, ROSI_OCCT_WARNING, -1, "",
                    std::string("making a solid of a closed shell failed: ") +
                        e.GetMessageString());
      }
    }
    builder.Add(out, shell);
  }
  for (TopExp_Explorer ex(rest, TopAbs_FACE); ex.More(); ex.Next()) {
    if (!in_shells.Contains(ex.Current())) builder.Add(out, ex.Current());
  }
  return out;
}

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

void count_topology(RosiOcctResult& r, const TopoDS_Shape& shape,
                    const TopTools_IndexedMapOfShape& faces, std::vector<int>& component) {
  RosiOcctSummary& s = r.summary;
  TopTools_IndexedMapOfShape solids, shells, edges, shell_faces;
  TopExp::MapShapes(shape, TopAbs_SOLID, solids);
  TopExp::MapShapes(shape, TopAbs_SHELL, shells);
  TopExp::MapShapes(shape, TopAbs_EDGE, edges);
  s.solids = solids.Extent();
  s.shells = shells.Extent();
  s.edges = edges.Extent();
  for (int i = 1; i <= shells.Extent(); ++i) {
    if (BRep_Tool::IsClosed(shells(i))) ++s.closed_shells;
    TopExp::MapShapes(shells(i), TopAbs_FACE, shell_faces);
  }
  s.free_faces = faces.Extent() - shell_faces.Extent();

  int n = faces.Extent();
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  TopTools_IndexedDataMapOfShapeListOfShape edge_faces;
  TopExp::MapShapesAndAncestors(shape, TopAbs_EDGE, TopAbs_FACE, edge_faces);
  for (int e = 1; e <= edge_faces.Extent(); ++e) {
    int first = -1;
    for (TopTools_ListOfShape::Iterator it(edge_faces(e)); it.More(); it.Next()) {
      int fi = faces.FindIndex(it.Value()) - 1;
      if (fi < 0) continue;
      if (first < 0) {
        first = fi;
      } else {
        int a = find_root(parent, first), b = find_root(parent, fi);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    }
  }
  component.assign(n, -1);
  std::vector<int> id_of_root(n, -1);
  int next = 0;
  for (int i = 0; i < n; ++i) {
    int root = find_root(parent, i);
    if (id_of_root[root] < 0) id_of_root[root] = next++;
    component[i] = id_of_root[root];
  }
  s.brep_components = next;
}

void extract(RosiOcctResult& r, const TopTools_IndexedMapOfShape& faces,
             const std::vector<int>& component) {
  RosiOcctSummary& s = r.summary;
  for (int fi = 1; fi <= faces.Extent(); ++fi) {
    TopoDS_Face face = TopoDS::Face(faces(fi));
    RosiOcctFace info{};
    info.reversed = face.Orientation() == TopAbs_REVERSED ? 1 : 0;
    info.component = component[fi - 1];
    try {
      OCC_CATCH_SIGNALS
      BRepAdaptor_Surface surf(face, Standard_False);
      info.surface_type = static_cast<int32_t>(surf.GetType());
      GProp_GProps props;
      BRepGProp::SurfaceProperties(face, props);
      info.area_mm2 = props.Mass();
      s.brep_area_mm2 += info.area_mm2;

      TopLoc_Location loc;
      Handle(Poly_Triangulation) tri = BRep_Tool::Triangulation(face, loc);
      if (!tri.IsNull() && tri->NbTriangles() > 0 && tri->NbNodes() > 0) {
        info.meshed = 1;
        gp_Trsf trsf = loc.Transformation();
        const uint32_t base = static_cast<uint32_t>(r.xyz.size() / 3);
        BRepLProp_SLProps slp(surf, 1, 1e-9);
        const bool uv = tri->HasUVNodes();
        for (int i = 1; i <= tri->NbNodes(); ++i) {
          gp_Pnt p = tri->Node(i).Transformed(trsf);
          r.xyz.push_back(p.X());
          r.xyz.push_back(p.Y());
          r.xyz.push_back(p.Z());
          double nx = 0, ny = 0, nz = 0;
          if (uv) {
            gp_Pnt2d t = tri->UVNode(i);
            // The adaptor carries the face location: this normal is already global.
            slp.SetParameters(t.X(), t.Y());
            if (slp.IsNormalDefined()) {
              gp_Dir d = slp.Normal();
              double sign = info.reversed ? -1.0 : 1.0;
              nx = sign * d.X();
              ny = sign * d.Y();
              nz = sign * d.Z();
            }
          }
          r.normals.push_back(nx);
          r.normals.push_back(ny);
          r.normals.push_back(nz);
        }
        for (int i = 1; i <= tri->NbTriangles(); ++i) {
          int a, b, c;
          tri->Triangle(i).Get(a, b, c);
          if (info.reversed) std::swap(b, c);
          r.abc.push_back(base + static_cast<uint32_t>(a - 1));
          r.abc.push_back(base + static_cast<uint32_t>(b - 1));
          r.abc.push_back(base + static_cast<uint32_t>(c - 1));
          r.tri_face.push_back(static_cast<uint32_t>(fi - 1));
        }
      }
    } catch (const Standard_Failure& e) {
      info.meshed = 0;
      add_message(r, ROSI_OCCT_WARNING, -1, "",
                  "face " + std::to_string(fi - 1) + ": " + e.DynamicType()->Name() + ": " +
                      e.GetMessageString());
    }
    r.faces.push_back(info);
  }
}

void run(RosiOcctResult& r, const char* path, const RosiOcctOptions& o) {
  RosiOcctSummary& s = r.summary;
  if (!file_readable(path)) {
    r.status = ROSI_OCCT_CANNOT_OPEN;
    r.error = "cannot open the file";
    return;
  }
  // Keep OCCT's own printing off stdout/stderr noise as far as it goes; checks are collected.
  Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_Printer));
  Interface_Static::SetCVal("xstep.cascade.unit", "MM");

  TopoDS_Shape shape = read_and_transfer(r, path, o.format);
  if (r.status != ROSI_OCCT_OK) return;

  auto t0 = Clock::now();
  double diag = bbox_diagonal(shape);
  TopoDS_Shape healed = heal(r, shape, o, diag);
  s.t_heal_s = seconds_since(t0);

  TopTools_IndexedMapOfShape faces;
  TopExp::MapShapes(healed, TopAbs_FACE, faces);
  s.faces = faces.Extent();
  if (faces.Extent() == 0) {
    TopTools_IndexedMapOfShape edges, vertices;
    TopExp::MapShapes(shape, TopAbs_EDGE, edges);
    TopExp::MapShapes(shape, TopAbs_VERTEX, vertices);
    r.status = ROSI_OCCT_NO_FACES;
    r.error = "the model has no faces (wireframe or points only: " +
              std::to_string(edges.Extent()) + " edges, " + std::to_string(vertices.Extent()) +
              " vertices)";
    return;
  }
  diag = bbox_diagonal(healed);
  s.bbox_diagonal_mm = diag;
  s.linear_deflection_mm = o.linear_deflection_mm > 0 ? o.linear_deflection_mm
                                                       : o.relative_linear_deflection * diag;
  s.angular_deflection_rad = o.angular_deflection_rad;

  t0 = Clock::now();
  {
    BRepMesh_IncrementalMesh mesher(healed, s.linear_deflection_mm, Standard_False,
                                    s.angular_deflection_rad, o.parallel != 0);
    if (!mesher.IsDone()) {
      add_message(r, ROSI_OCCT_WARNING, -1, "", "BRepMesh reported not done");
    }
  }
  s.t_mesh_s = seconds_since(t0);

  t0 = Clock::now();
  std::vector<int> component;
  count_topology(r, healed, faces, component);
  extract(r, faces, component);
  for (TopExp_Explorer ex(healed, TopAbs_SOLID); ex.More(); ex.Next()) {
    try {
      OCC_CATCH_SIGNALS
      GProp_GProps props;
      BRepGProp::VolumeProperties(ex.Current(), props);
      s.brep_volume_mm3 += props.Mass();
    } catch (const Standard_Failure&) {
    }
  }
  s.t_extract_s = seconds_since(t0);
}

}  // namespace

extern "C" {

RosiOcctResult* rosi_occt_import(const char* path_utf8, const RosiOcctOptions* opts) {
  RosiOcctResult* r = nullptr;
  try {
    r = new RosiOcctResult();
  } catch (...) {
    return nullptr;
  }
  try {
    if (path_utf8 == nullptr || opts == nullptr ||
        (opts->format != ROSI_OCCT_STEP && opts->format != ROSI_OCCT_IGES)) {
      r->status = ROSI_OCCT_BAD_ARGUMENT;
      r->error = "bad argument to rosi_occt_import";
      return r;
    }
    // Turn access violations etc. into OSD exceptions; no floating-point traps (they would
    // also fire in the caller's code).
    OSD::SetSignal(Standard_False);
    OCC_CATCH_SIGNALS
    run(*r, path_utf8, *opts);
  } catch (const Standard_Failure& e) {
    r->status = ROSI_OCCT_EXCEPTION;
    r->error = std::string("OpenCASCADE exception ") + e.DynamicType()->Name() + ": " +
               e.GetMessageString();
  } catch (const std::exception& e) {
    r->status = ROSI_OCCT_EXCEPTION;
    r->error = std::string("C++ exception: ") + e.what();
  } catch (...) {
    r->status = ROSI_OCCT_EXCEPTION;
    r->error = "unknown C++ exception";
  }
  return r;
}

void rosi_occt_free(RosiOcctResult* r) { delete r; }

int32_t rosi_occt_status(const RosiOcctResult* r) { return r ? r->status : ROSI_OCCT_BAD_ARGUMENT; }

const char* rosi_occt_error(const RosiOcctResult* r) { return r ? r->error.c_str() : ""; }

const RosiOcctSummary* rosi_occt_summary(const RosiOcctResult* r) {
  return r ? &r->summary : nullptr;
}

size_t rosi_occt_faces(const RosiOcctResult* r, const RosiOcctFace** faces) {
  *faces = r->faces.data();
  return r->faces.size();
}

size_t rosi_occt_nodes(const RosiOcctResult* r, const double** xyz, const double** normals) {
  *xyz = r->xyz.data();
  *normals = r->normals.data();
  return r->xyz.size() / 3;
}

size_t rosi_occt_triangles(const RosiOcctResult* r, const uint32_t** abc, const uint32_t** face) {
  *abc = r->abc.data();
  *face = r->tri_face.data();
  return r->tri_face.size();
}

size_t rosi_occt_message_count(const RosiOcctResult* r) { return r ? r->messages.size() : 0; }

int32_t rosi_occt_message(const RosiOcctResult* r, size_t i, int32_t* severity, int32_t* entity,
                          const char** label, const char** text) {
  if (!r || i >= r->messages.size()) return 0;
  const BridgeMessage& m = r->messages[i];
  *severity = m.severity;
  *entity = m.entity;
  *label = m.label.c_str();
  *text = m.text.c_str();
  return 1;
}

const char* rosi_occt_version(void) { return OCC_VERSION_COMPLETE; }

void rosi_occt_worker_init(void) {
#ifdef __linux__
  prctl(PR_SET_PDEATHSIG, SIGKILL);
#endif
}

}  // extern "C"
