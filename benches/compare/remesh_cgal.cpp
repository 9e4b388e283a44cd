// CGAL isotropic remeshing driver for benches/compare/remesh.sh.
// Usage: remesh_cgal IN.obj OUT.obj TARGET_LENGTH ITERATIONS FEATURE_ANGLE_DEG
// Sharp edges (dihedral angle above FEATURE_ANGLE_DEG) are constrained: they may be split or
// collapsed but not flipped, and their vertices do not move (CGAL's documented behaviour of
// edge_is_constrained_map with protect_constraints(false)). Prints one JSON line with the wall
// and CPU time (std::clock: the process, all threads) of feature detection and remeshing.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/IO/polygon_mesh_io.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>

#include <chrono>
#include <ctime>
#include <cstdlib>
#include <iostream>

namespace PMP = CGAL::Polygon_mesh_processing;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;

int main(int argc, char** argv) {
  if (argc != 6) {
    std::cerr << "usage: remesh_cgal IN OUT L ITERATIONS ANGLE_DEG\n";
    return 2;
  }
  Mesh mesh;
  if (!PMP::IO::read_polygon_mesh(argv[1], mesh) || is_empty(mesh)) {
    std::cerr << argv[1] << ": cannot read\n";
    return 2;
  }
  const double L = std::atof(argv[3]);
  const unsigned iterations = static_cast<unsigned>(std::atoi(argv[4]));
  const double angle = std::atof(argv[5]);
  const auto in_faces = num_faces(mesh);
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  auto eif = get(CGAL::edge_is_feature, mesh);
  PMP::detect_sharp_edges(mesh, angle, eif);
  PMP::isotropic_remeshing(faces(mesh), L, mesh,
                           CGAL::parameters::number_of_iterations(iterations)
                               .edge_is_constrained_map(eif));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double c = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  mesh.collect_garbage();
  if (!CGAL::IO::write_polygon_mesh(argv[2], mesh, CGAL::parameters::stream_precision(17))) {
    std::cerr << argv[2] << ": cannot write\n";
    return 2;
  }
  std::cout << "{\"seconds\": " << s << ", \"cpu_seconds\": " << c << ", \"faces_in\": " << in_faces
            << ", \"faces_out\": " << num_faces(mesh) << "}\n";
  return 0;
}
