//! One file per subcommand; `anyhow` lives only here, at the binary's edge.

pub mod accuracy;
pub mod assets;
pub mod bench;
#[cfg(feature = "editor")]
pub mod edit;
pub mod farm;
pub mod flip;
pub mod info;
pub mod manifest;
pub mod nodes;
pub mod output;
#[cfg(feature = "editor")]
pub mod preview_bench;
pub mod progress;
pub mod render;
pub mod speed;
pub mod validate;
pub mod view;
#[cfg(feature = "editor")]
pub mod window_bench;
