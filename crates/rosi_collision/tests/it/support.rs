//! The default cell with the demonstrator placed on the table.

use rosi_cell::Project;
use rosi_collision::{CollisionOptions, Scene};
use rosi_core::math::{Pose, Translation3};
use rosi_core::mesh::TriMesh;
use rosi_shapes::{generate, ShapeKind, ShapeOptions};

/// The demonstrator (about `triangles` triangles) centred on the table top of `project`, its
/// lowest point on the top (the `Placement::Auto` rule), in world coordinates.
pub fn placed_demonstrator(project: &Project, triangles: usize) -> TriMesh {
    let mut mesh = generate(
        ShapeKind::Demonstrator,
        &ShapeOptions::default().with_target_triangles(triangles),
    );
    let b = mesh.bounding_box().unwrap();
    let c = b.center();
    let pose: Pose = project.holder.pose * Translation3::new(-c.x, -c.y, -b.min.z);
    mesh.transform(|p| pose * p, |n| pose.rotation * n);
    mesh
}

pub fn default_scene() -> (Project, Scene) {
    let project = Project::default();
    let mesh = placed_demonstrator(&project, 4000);
    let scene = Scene::new(&project, &mesh, &CollisionOptions::default()).unwrap();
    (project, scene)
}

/// One default scene shared by the property tests.
pub fn shared_scene() -> &'static (Project, Scene) {
    static SCENE: std::sync::OnceLock<(Project, Scene)> = std::sync::OnceLock::new();
    SCENE.get_or_init(default_scene)
}
