//! `--allow-outside-assets` and `--assets-root`: where the files that models and
//! graphs name may be (`inkgraph::untrusted::Confinement`), shared by `render` and
//! `validate`.

use std::path::PathBuf;

use inkgraph::untrusted::Confinement;

/// Where files named by models and graphs may be.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct AssetArgs {
    /// Let models and graphs name files outside their own folder (a glTF URI with
    /// `..`, an absolute paper.texture). Off by default: a file someone else made reads
    /// only what lies beside it, as glTF resolves relative URIs.
    #[arg(long)]
    allow_outside_assets: bool,
    /// Also allow the files inside DIR (a folder of shared textures), wherever the
    /// model or the graph is.
    #[arg(long, value_name = "DIR", conflicts_with = "allow_outside_assets")]
    assets_root: Option<PathBuf>,
}

impl AssetArgs {
    /// The confinement these flags ask for.
    pub fn confinement(&self) -> anyhow::Result<Confinement> {
        if self.allow_outside_assets {
            return Ok(Confinement::anywhere());
        }
        match &self.assets_root {
            Some(root) => {
                Confinement::with_root(root).map_err(|e| anyhow::anyhow!("--assets-root: {e}"))
            }
            None => Ok(Confinement::confined()),
        }
    }
}
