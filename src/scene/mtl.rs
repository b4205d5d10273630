//! An OBJ's MTL libraries and materials, for [`super::obj_loader`]: each library
//! `tobj` asks for is found beside the OBJ (confined to the model's folder), read
//! with a size limit and made safe for `tobj`'s parser ([`MtlLibraries`]); the
//! materials the objects use then become the model's, with their `map_Kd` textures
//! ([`ObjMaterials`]). Whatever goes wrong here is a warning and the default
//! material or no texture, never a failure.

use std::cell::RefCell;
use std::collections::HashMap;
use std::io::Cursor;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use super::builder::ModelBuilder;
use super::load::MAX_MTL_FILE_BYTES;
use super::model::Material;
use super::obj_loader::parse_f32;
use super::texture::{load_image_file, srgb_to_linear};
use crate::untrusted::{read_file, Confinement};

/// The material libraries of one OBJ, read when `tobj` asks for them
/// ([`MtlLibraries::load`], which `tobj` calls through a shared reference: hence the
/// cells). It keeps the warnings, and the folder of the MTL that defined each
/// material, which that material's `map_Kd` path is relative to.
pub(super) struct MtlLibraries<'a> {
    /// The OBJ's folder; `None` for an OBJ loaded from memory, which has none.
    dir: Option<&'a Path>,
    /// The OBJ, as warnings name it.
    file: &'a str,
    confinement: &'a Confinement,
    warnings: RefCell<Vec<String>>,
    /// Material name → folder of the MTL that defined it (for map_Kd paths).
    material_dirs: RefCell<HashMap<String, PathBuf>>,
}

impl<'a> MtlLibraries<'a> {
    pub(super) fn new(dir: Option<&'a Path>, file: &'a str, confinement: &'a Confinement) -> Self {
        Self {
            dir,
            file,
            confinement,
            warnings: RefCell::new(Vec::new()),
            material_dirs: RefCell::new(HashMap::new()),
        }
    }

    /// `tobj`'s material loader: the materials of the library `mtl` names, or (with a
    /// warning) an error, which `tobj` takes as "no materials from it".
    pub(super) fn load(&self, mtl: &Path) -> tobj::MTLLoadResult {
        match self.read_library(&mtl.display().to_string()) {
            Ok((path, text)) => self.parse_library(&path, &text),
            Err(warning) => {
                self.warnings.borrow_mut().push(warning);
                Err(tobj::LoadError::OpenFileFailed)
            }
        }
    }

    /// Finds the library `shown` names next to the OBJ, inside the model's folder, and
    /// reads it (up to [`MAX_MTL_FILE_BYTES`]); otherwise the warning saying why not.
    fn read_library(&self, shown: &str) -> Result<(PathBuf, String), String> {
        let Some(dir) = self.dir else {
            return Err(format!(
                "material library '{shown}' not loaded (the OBJ was loaded from memory); using the default material"
            ));
        };
        let lookup = Lookup {
            model_dir: dir,
            confinement: self.confinement,
        };
        let path = match lookup.find(dir, shown) {
            Ok(Some(path)) => path,
            Ok(None) => {
                return Err(format!(
                    "material library '{shown}' not found next to {}; using the default material",
                    self.file
                ));
            }
            Err(outside) => {
                return Err(format!(
                    "material library {outside}; using the default material"
                ));
            }
        };
        match read_file(&path, MAX_MTL_FILE_BYTES) {
            Ok(b) => Ok((path, String::from_utf8_lossy(&b).into_owned())),
            Err(e) => Err(format!(
                "material library {} {e}; using the default material",
                path.display()
            )),
        }
    }

    /// Parses a library read from `path`: made safe first ([`sanitize_mtl`]), with
    /// any panic in `tobj` caught all the same; notes the folder of each material it
    /// defines.
    fn parse_library(&self, path: &Path, text: &str) -> tobj::MTLLoadResult {
        let mtl_label = path.display().to_string();
        let clean = sanitize_mtl(text, &mtl_label, &mut self.warnings.borrow_mut());
        let parsed = catch_unwind(AssertUnwindSafe(|| {
            tobj::load_mtl_buf(&mut Cursor::new(clean.as_bytes()))
        }))
        .unwrap_or(Err(tobj::LoadError::GenericFailure));
        match parsed {
            Ok((mats, map)) => {
                let mtl_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
                for m in &mats {
                    self.material_dirs
                        .borrow_mut()
                        .insert(m.name.clone(), mtl_dir.clone());
                }
                Ok((mats, map))
            }
            Err(e) => {
                self.warnings.borrow_mut().push(format!(
                    "material library {mtl_label} cannot be parsed ({e}); using the default material"
                ));
                Err(e)
            }
        }
    }

    /// The warnings, in the order they arose, and each material's MTL folder.
    pub(super) fn finish(self) -> (Vec<String>, HashMap<String, PathBuf>) {
        (self.warnings.into_inner(), self.material_dirs.into_inner())
    }
}

/// The model's materials for an OBJ's objects. Each `tobj` material (or the default
/// grey, for objects without a defined one) is added when an object first uses it,
/// so only used materials are kept, in order of first use; each texture file is
/// loaded once.
pub(super) struct ObjMaterials<'a> {
    materials: &'a [tobj::Material],
    /// Material name → folder of the MTL that defined it ([`MtlLibraries::finish`]).
    dirs: HashMap<String, PathBuf>,
    /// The OBJ's folder, which textures must lie in; `None` for an OBJ from memory.
    model_folder: Option<&'a Path>,
    confinement: &'a Confinement,
    /// `tobj` material index (`None`: no material) → the builder's material.
    added: HashMap<Option<usize>, u32>,
    /// Texture file → the builder's texture, `None` where it could not be loaded.
    textures: HashMap<PathBuf, Option<u32>>,
}

impl<'a> ObjMaterials<'a> {
    pub(super) fn new(
        materials: &'a [tobj::Material],
        dirs: HashMap<String, PathBuf>,
        model_folder: Option<&'a Path>,
        confinement: &'a Confinement,
    ) -> Self {
        Self {
            materials,
            dirs,
            model_folder,
            confinement,
            added: HashMap::new(),
            textures: HashMap::new(),
        }
    }

    /// The builder's material for an object with `tobj`'s `material_id` (an index
    /// past the defined materials counts as none).
    pub(super) fn for_object(&mut self, b: &mut ModelBuilder, material_id: Option<usize>) -> u32 {
        let key = material_id.filter(|&i| i < self.materials.len());
        if let Some(&m) = self.added.get(&key) {
            return m;
        }
        let m = match key {
            None => b.add_material(Material::default_grey()),
            Some(i) => self.add(b, i),
        };
        self.added.insert(key, m);
        m
    }

    /// Adds `tobj` material `i`: `Kd` linearized from sRGB (white under a texture
    /// without it, else the default grey's 0.8), `d` as alpha, and its texture.
    fn add(&mut self, b: &mut ModelBuilder, i: usize) -> u32 {
        let materials = self.materials;
        let mtl = &materials[i];
        let texture = self.texture(b, mtl);
        let kd = mtl
            .diffuse
            .map(|c| c.map(|x| x as f32))
            .unwrap_or(if texture.is_some() {
                [1.0; 3]
            } else {
                [0.8; 3]
            });
        let alpha = mtl
            .dissolve
            .map(|d| d as f32)
            .filter(|d| d.is_finite())
            .unwrap_or(1.0)
            .clamp(0.0, 1.0);
        b.add_material(Material {
            name: mtl.name.clone(),
            base_color: [
                srgb_to_linear(kd[0]),
                srgb_to_linear(kd[1]),
                srgb_to_linear(kd[2]),
                alpha,
            ],
            texture,
        })
    }

    /// The material's `map_Kd` texture (`tobj` reads only that spelling of the key;
    /// another case is found among its unknown parameters), looked up from its MTL's
    /// folder and inside the model's.
    fn texture(&mut self, b: &mut ModelBuilder, mtl: &tobj::Material) -> Option<u32> {
        let dir = self.dirs.get(&mtl.name).cloned().unwrap_or_default();
        let spec = mtl.diffuse_texture.clone().or_else(|| {
            mtl.unknown_param
                .iter()
                .find(|(k, _)| k.eq_ignore_ascii_case("map_kd"))
                .map(|(_, v)| v.clone())
        })?;
        let lookup = Lookup {
            model_dir: self.model_folder.unwrap_or(&dir),
            confinement: self.confinement,
        };
        let found = TextureSpec {
            dir: &dir,
            spec: &spec,
            material: &mtl.name,
        };
        load_texture(b, &mut self.textures, &lookup, found)
    }
}

/// Makes MTL text safe for `tobj`: colour lines get exactly three numbers (a
/// single value is repeated, as the MTL spec says; `spectral`/`xyz` forms are
/// dropped), scalar lines with no number are dropped, tabs become spaces.
fn sanitize_mtl(src: &str, mtl: &str, warnings: &mut Vec<String>) -> String {
    let mut out = String::with_capacity(src.len());
    for (i, raw) in src.lines().enumerate() {
        let line = raw.replace('\t', " ");
        let mut words = line.split_whitespace();
        let keyword = words.next().unwrap_or("");
        let args: Vec<&str> = words.collect();
        match keyword {
            "Ka" | "Kd" | "Ks" | "Ke" | "Tf" => {
                let nums: Option<Vec<f32>> = args.iter().map(|t| parse_f32(t)).collect();
                match nums.as_deref() {
                    Some([r]) => out.push_str(&format!("{keyword} {r:?} {r:?} {r:?}\n")),
                    Some([r, g, b, ..]) => out.push_str(&format!("{keyword} {r:?} {g:?} {b:?}\n")),
                    _ => warnings.push(format!(
                        "{mtl}: line {}: unsupported colour '{}' ignored",
                        i + 1,
                        line.trim()
                    )),
                }
            }
            "Ns" | "Ni" | "d" | "Tr" => match args.iter().rev().find_map(|t| parse_f32(t)) {
                Some(v) => out.push_str(&format!("{keyword} {v:?}\n")),
                None => warnings.push(format!(
                    "{mtl}: line {}: unreadable value '{}' ignored",
                    i + 1,
                    line.trim()
                )),
            },
            "illum" => {
                if args.first().and_then(|t| t.parse::<u8>().ok()).is_some() {
                    out.push_str(line.trim());
                    out.push('\n');
                }
            }
            _ => {
                out.push_str(line.trim_end());
                out.push('\n');
            }
        }
    }
    out
}

/// The file name in a `map_Kd` value, with `-option args` prefixes removed.
fn texture_file_name(spec: &str) -> Option<String> {
    let tokens: Vec<&str> = spec.split_whitespace().collect();
    let is_num = |t: &str| t.parse::<f32>().is_ok();
    let mut i = 0;
    // Always leave at least one token: the file name.
    while i + 1 < tokens.len() && tokens[i].starts_with('-') && !is_num(tokens[i]) {
        let opt = tokens[i];
        i += 1;
        let (max_args, numeric_only) = match opt {
            "-blendu" | "-blendv" | "-cc" | "-clamp" | "-imfchan" | "-type" | "-texres"
            | "-boost" | "-bm" => (1, false),
            "-mm" => (2, true),
            "-o" | "-s" | "-t" => (3, true),
            _ => (3, true),
        };
        let mut taken = 0;
        while taken < max_args && i + 1 < tokens.len() && (!numeric_only || is_num(tokens[i])) {
            i += 1;
            taken += 1;
        }
    }
    let name = tokens[i..].join(" ");
    (!name.is_empty()).then_some(name)
}

/// Where an OBJ's files are looked up: beside the file that names them, and admitted
/// only inside the model's folder (unless [`LoadOptions::confinement`] allows more).
struct Lookup<'a> {
    model_dir: &'a Path,
    confinement: &'a Confinement,
}

impl Lookup<'_> {
    /// The file `name` names from `dir` ([`resolve_relative`]): `Ok(None)` when there
    /// is none, an error when it lies outside the model's folder.
    fn find(&self, dir: &Path, name: &str) -> Result<Option<PathBuf>, String> {
        let Some(found) = resolve_relative(dir, name) else {
            return Ok(None);
        };
        self.confinement
            .admit(
                self.model_dir,
                &found,
                Path::new(name),
                "the model's folder",
            )
            .map(Some)
    }
}

/// Finds `name` (an MTL-relative path, maybe with backslashes or a Windows drive)
/// next to the MTL: exact path, then a case-insensitive match, then the bare file
/// name in the MTL's folder.
fn resolve_relative(dir: &Path, name: &str) -> Option<PathBuf> {
    let normalized = name.replace('\\', "/");
    let rel = Path::new(&normalized);
    let direct = dir.join(rel);
    if direct.is_file() {
        return Some(direct);
    }
    let case_insensitive = |folder: &Path, file: &str| -> Option<PathBuf> {
        let want = file.to_lowercase();
        std::fs::read_dir(folder).ok()?.flatten().find_map(|e| {
            let p = e.path();
            (p.is_file() && e.file_name().to_string_lossy().to_lowercase() == want).then_some(p)
        })
    };
    let file_name = rel.file_name()?.to_string_lossy().into_owned();
    let in_parent = direct
        .parent()
        .and_then(|parent| case_insensitive(parent, &file_name));
    if in_parent.is_some() {
        return in_parent;
    }
    let bare = dir.join(&file_name);
    if bare.is_file() {
        return Some(bare);
    }
    case_insensitive(dir, &file_name)
}

/// A `map_Kd` value as an MTL gives it.
struct TextureSpec<'a> {
    /// The MTL's folder, which the value is relative to.
    dir: &'a Path,
    /// The value, options and all.
    spec: &'a str,
    /// The material it belongs to, for warnings.
    material: &'a str,
}

/// Loads (once per file) the texture named by a `map_Kd` value, relative to the
/// MTL's folder and inside the model's. Problems become warnings and `None`.
fn load_texture(
    b: &mut ModelBuilder,
    cache: &mut HashMap<PathBuf, Option<u32>>,
    lookup: &Lookup<'_>,
    texture: TextureSpec<'_>,
) -> Option<u32> {
    let TextureSpec {
        dir,
        spec,
        material,
    } = texture;
    let Some(name) = texture_file_name(spec) else {
        b.warn(format!(
            "material '{material}': cannot read the map_Kd value '{spec}'"
        ));
        return None;
    };
    let path = match lookup.find(dir, &name) {
        Ok(Some(path)) => path,
        Ok(None) => {
            b.warn(format!(
                "texture '{name}' of material '{material}' not found in {}; drawn untextured",
                dir.display()
            ));
            return None;
        }
        Err(outside) => {
            b.warn(format!(
                "material '{material}': texture {outside}; drawn untextured"
            ));
            return None;
        }
    };
    if let Some(&t) = cache.get(&path) {
        return t;
    }
    let t = match load_image_file(&path) {
        Ok(tex) => Some(b.add_texture(tex)),
        Err(e) => {
            b.warn(format!("material '{material}': {e}; drawn untextured"));
            None
        }
    };
    cache.insert(path, t);
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_kd_options_are_skipped_and_spaces_kept() {
        assert_eq!(
            texture_file_name(".\\SpiderTex.jpg").as_deref(),
            Some(".\\SpiderTex.jpg")
        );
        assert_eq!(
            texture_file_name("-s 1 1 1 -o 0.5 0.5 -bm 0.2 my tex.png").as_deref(),
            Some("my tex.png")
        );
        assert_eq!(
            texture_file_name("-clamp on a.png").as_deref(),
            Some("a.png")
        );
        assert_eq!(texture_file_name("-blendu").as_deref(), Some("-blendu"));
        assert_eq!(texture_file_name("   "), None);
    }

    #[test]
    fn short_and_odd_mtl_colours_cannot_break_the_parser() {
        let mut w = Vec::new();
        let clean = sanitize_mtl(
            "newmtl a\nKd 0.5\nKs spectral x.rfl\nNs\nd -halo 0.5\n",
            "x.mtl",
            &mut w,
        );
        assert!(clean.contains("Kd 0.5 0.5 0.5"));
        assert!(clean.contains("d 0.5"));
        assert_eq!(w.len(), 2, "{w:?}");
        let (mats, _) = tobj::load_mtl_buf(&mut Cursor::new(clean.as_bytes())).unwrap();
        assert_eq!(mats[0].diffuse, Some([0.5, 0.5, 0.5]));
    }
}
