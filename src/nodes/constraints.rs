//! Constraints between the parameters of one node that no single range expresses. The
//! graph checker asks for them through [`crate::graph::Catalog::check_params`], so a
//! graph that `validate` accepts does not fail the same check at render time.
//!
//! They live here rather than in each kind's file because `NodeKind` has no hook for
//! them yet; each rule mirrors the error its kind's `encode` would raise.

use crate::graph::ParamSet;

/// Every broken constraint of a `kind` node with these parameters, as
/// `(parameter, what is wrong)`.
pub fn check(kind: &str, params: &ParamSet) -> Vec<(&'static str, String)> {
    let mut problems = Vec::new();
    if kind == "scene"
        && params.choice("light") == "custom"
        && crate::scene::light::unit_direction(params.vec3("light_direction").into()).is_none()
    {
        problems.push((
            "light_direction",
            "[0, 0, 0] has no direction: with light: \"custom\" give a non-zero vector toward the light".to_string(),
        ));
    }
    if kind == "tam" {
        if let Err(e) = super::tonal_art_map::TamParams::check(&super::tam::tam_params(params)) {
            problems.push((e.parameter(), e.to_string()));
        }
    }
    problems
}
