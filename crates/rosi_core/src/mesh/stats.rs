//! Mesh statistics (placeholder).
/// Mesh statistics.
#[derive(Clone, Debug)]
pub struct MeshStats;
/// Valence statistics.
#[derive(Clone, Debug)]
pub struct ValenceStats;
/// Quality statistics.
#[derive(Clone, Debug)]
pub struct QualityStats;
