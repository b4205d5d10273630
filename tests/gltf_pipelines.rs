//! Models as real pipelines ship them (#35): the shipped Fox and BoxTextured through
//! glTF-Transform 4.5.1 (`tests/data/gltf_transform/`, made by its `make.sh`), each
//! rendered beside the model it was made from. Run on whichever backend wgpu picks,
//! so CI checks Vulkan and GL (`WGPU_BACKEND=gl`).

mod common;

use std::path::PathBuf;

use inkgraph::runtime::Image;
use inkgraph::scene::{load_model, Model};

fn data(name: &str) -> PathBuf {
    common::root().join("tests/data/gltf_transform").join(name)
}

fn load(path: PathBuf) -> Model {
    load_model(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The BoxTextured every box fixture is made from.
fn box_original() -> Model {
    load(common::root().join("assets/BoxTextured/BoxTextured.gltf"))
}

/// Side of the renders: small, as the silhouette and colours are what is compared.
const SIZE: u32 = 128;

/// The scene node's `output` for `model`, framed by the default camera.
fn render(output: &str, model: Model) -> Image {
    common::render(&common::scene_only(output, ""), model, SIZE).image
}

/// How two renders of one model differ: the masks' intersection over union, and the
/// albedo's mean and largest channel difference over the pixels both cover, less
/// the 2 % of those pixels that differ most (texels on either side of a seam or an
/// edge move by a pixel when positions or uvs are quantized).
struct Difference {
    iou: f32,
    mean: f32,
    p98: f32,
}

fn difference(original: Model, fixture: Model) -> Difference {
    let masks = [
        render("mask", original.clone()),
        render("mask", fixture.clone()),
    ];
    let albedo = [render("albedo", original), render("albedo", fixture)];
    let covered = |image: &Image, i: usize| image.pixels[i][0] > 0.5;
    let (mut both, mut either) = (0usize, 0usize);
    let mut diffs = Vec::new();
    for i in 0..masks[0].pixels.len() {
        let (a, b) = (covered(&masks[0], i), covered(&masks[1], i));
        either += usize::from(a || b);
        if a && b {
            both += 1;
            let (x, y) = (albedo[0].pixels[i], albedo[1].pixels[i]);
            diffs.push((0..3).map(|c| (x[c] - y[c]).abs()).fold(0.0, f32::max));
        }
    }
    assert!(
        both > 500,
        "the model covers {both} pixels: nothing to compare"
    );
    diffs.sort_by(f32::total_cmp);
    Difference {
        iou: both as f32 / either as f32,
        mean: diffs.iter().sum::<f32>() / diffs.len() as f32,
        p98: diffs[diffs.len() * 98 / 100],
    }
}

/// How far the albedo may differ: the mean and the 98th percentile of the largest
/// channel difference, in 0..1.
#[derive(Clone, Copy)]
struct Tolerance {
    mean: f32,
    p98: f32,
}

/// Quantisation error: uvs stored in 12 to 16 bits move a sample by under 1/4096 of
/// the texture (the Fox's is 64² texels of flat colour), so the mean stays well under
/// 1/255 and only texels along the texture's colour borders differ (measured: a mean
/// of 0.10/255 and a 98th percentile of 0.9/255 at most); a wrong decode (uvs off by a
/// factor, a channel swapped, an untextured material) moves the mean by tens of /255.
const QUANTIZED: Tolerance = Tolerance {
    mean: 1.0 / 255.0,
    p98: 8.0 / 255.0,
};

/// Lossy WebP at glTF-Transform's default quality: measured a mean of 3.6/255 and a
/// 98th percentile of 26/255 (the Cesium logo's sharp colour borders ring); an
/// undecoded texture (the default grey) differs by over 100/255.
const LOSSY_WEBP: Tolerance = Tolerance {
    mean: 6.0 / 255.0,
    p98: 40.0 / 255.0,
};

/// Fails unless `fixture` renders like `original`: mask IoU ≥ 0.99 (the bar)
/// and the albedo within `tolerance`.
fn assert_renders_alike(row: &str, original: Model, fixture: Model, tolerance: Tolerance) {
    let d = difference(original, fixture);
    eprintln!(
        "{row}: IoU {:.4}, mean {:.2}/255, p98 {:.2}/255",
        d.iou,
        d.mean * 255.0,
        d.p98 * 255.0
    );
    assert!(d.iou >= 0.99, "{row}: mask IoU {} < 0.99", d.iou);
    assert!(
        d.mean <= tolerance.mean && d.p98 <= tolerance.p98,
        "{row}: albedo differs by {:.2}/255 on average, {:.2}/255 at the 98th percentile",
        d.mean * 255.0,
        d.p98 * 255.0
    );
}

/// The Fox row `row` (fixture `file`) loads without a warning and renders like the
/// small Fox it was made from.
fn assert_fox_row(row: &str, file: &str) {
    let fixture = load(data(file));
    assert!(fixture.warnings.is_empty(), "{row}: {:?}", fixture.warnings);
    assert_renders_alike(row, load(data("fox.glb")), fixture, QUANTIZED);
}

#[test]
fn quantized_fox_renders_like_the_fox() {
    assert_fox_row("quantize", "fox_quantize.glb");
}

#[test]
fn meshopt_fox_renders_like_the_fox() {
    assert_fox_row("meshopt", "fox_meshopt.glb");
}

#[test]
fn optimized_fox_renders_like_the_fox() {
    // `optimize` also simplifies (to an error of 1e-4 of the size) and resamples clips.
    assert_fox_row("optimize", "fox_optimize.glb");
}

#[test]
fn welded_unlit_box_renders_like_the_box_and_says_unlit_is_ignored() {
    let fixture = load(data("box_weld_unlit.glb"));
    assert_eq!(
        fixture
            .warnings
            .iter()
            .filter(|w| w.contains("KHR_materials_unlit"))
            .count(),
        1,
        "one warning names the ignored extension: {:?}",
        fixture.warnings
    );
    assert_renders_alike("weld + unlit", box_original(), fixture, QUANTIZED);
}

#[test]
fn quantized_box_renders_like_the_box() {
    assert_renders_alike(
        "quantize box",
        box_original(),
        load(data("box_quantize.glb")),
        QUANTIZED,
    );
}

#[test]
fn meshopt_box_with_octahedral_normals_renders_like_the_box() {
    assert_renders_alike(
        "meshopt box",
        box_original(),
        load(data("box_meshopt.glb")),
        QUANTIZED,
    );
}

#[test]
fn webp_box_renders_like_the_box() {
    let fixture = load(data("box_webp.glb"));
    assert!(
        fixture.materials.iter().any(|m| m.texture.is_some()),
        "the WebP texture is decoded: {:?}",
        fixture.warnings
    );
    assert_renders_alike("webp", box_original(), fixture, LOSSY_WEBP);
}

#[test]
fn lossless_webp_box_renders_exactly_like_the_box() {
    // The same texels: what differs is the float rounding of the interpolated uvs
    // (measured: a mean under 0.01/255).
    let exact = Tolerance {
        mean: 0.1 / 255.0,
        p98: 1.0 / 255.0,
    };
    let fixture = load(data("box_webp_lossless.glb"));
    assert_renders_alike("webp lossless", box_original(), fixture, exact);
}

#[test]
fn draco_box_is_refused_naming_the_extension_and_the_command_that_removes_it() {
    let e = load_model(&data("box_draco.glb"))
        .expect_err("Draco is not decoded")
        .to_string();
    assert!(e.contains("box_draco.glb"), "{e}");
    assert!(
        e.contains("requires the glTF extension KHR_draco_mesh_compression"),
        "{e}"
    );
    assert!(e.contains("gltf-transform copy"), "{e}");
    assert!(
        !e.contains("Missing data"),
        "not the validator's words: {e}"
    );
}
