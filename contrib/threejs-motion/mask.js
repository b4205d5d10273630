// three.js peer, mode `mask`: the model posed by AnimationMixer at clip time t, drawn flat
// white (MeshBasicMaterial, DoubleSide, no antialiasing) on black, isometric ortho camera.
// URL params: model, clip (name; empty = rest pose, no mixer), t (s), size (px),
// frame = clip    : inkgraph's framing: fit every skinned vertex of every pose of the clip
//                   sampled at fps (i/fps, 0..duration, both ends) - or of the rest pose
//                   without a clip - centred on their iso projection, filling 0.9
//         bounds  : the existing peer's framing: posed mesh bounding-box corners, 8% margin
// Result is published as the promise window.__mask (read by mask.mjs).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const q = new URLSearchParams(location.search);
const P = {
  model: q.get('model'), clip: q.get('clip') || '', t: Number(q.get('t') || 0),
  size: Number(q.get('size') || 256), frame: q.get('frame') || 'clip', fps: Number(q.get('fps') || 24),
};

// Skinned (and morphed) positions of every mesh vertex, world space, at the current pose.
function posedVertices(root) {
  root.updateMatrixWorld(true);
  const out = [];
  const v = new THREE.Vector3();
  root.traverse((o) => {
    if (!o.isMesh) return;
    const n = o.geometry.attributes.position.count;
    for (let i = 0; i < n; i++) {
      o.getVertexPosition(i, v); // morphs + applyBoneTransform (mesh-local)
      out.push(v.clone().applyMatrix4(o.matrixWorld));
    }
  });
  return out;
}

function worldCorners(root) { // as bench.js
  root.updateMatrixWorld(true);
  const pts = [];
  root.traverse((o) => {
    if (!o.isMesh) return;
    let box;
    if (o.isSkinnedMesh) { o.computeBoundingBox(); box = o.boundingBox; }
    else { if (!o.geometry.boundingBox) o.geometry.computeBoundingBox(); box = o.geometry.boundingBox; }
    for (let i = 0; i < 8; i++) {
      const c = new THREE.Vector3(i & 1 ? box.max.x : box.min.x, i & 2 ? box.max.y : box.min.y, i & 4 ? box.max.z : box.min.z);
      pts.push(o.isSkinnedMesh ? c : c.applyMatrix4(o.matrixWorld));
    }
  });
  return pts;
}

async function run() {
  const canvas = document.createElement('canvas');
  document.body.appendChild(canvas);
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(P.size, P.size);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x000000);
  const gltf = await new GLTFLoader().loadAsync(P.model);
  const root = gltf.scene;
  scene.add(root);
  const white = new THREE.MeshBasicMaterial({ color: 0xffffff, side: THREE.DoubleSide });
  root.traverse((o) => { if (o.isMesh) { o.material = white; o.frustumCulled = false; } });

  let mixer = null, clip = null;
  if (P.clip) {
    clip = gltf.animations.find((c) => c.name === P.clip);
    if (!clip) throw new Error(`no clip ${P.clip}; have ${gltf.animations.map((c) => c.name)}`);
    mixer = new THREE.AnimationMixer(root);
    mixer.clipAction(clip).play();
  }
  const pose = (t) => { if (mixer) { mixer.setTime(t); } root.updateMatrixWorld(true); };

  // Points the camera fits.
  let pts;
  if (P.frame === 'clip') {
    pts = [];
    if (clip) {
      const d = clip.duration, steps = Math.max(1, Math.ceil(d * P.fps));
      for (let i = 0; i <= steps; i++) { pose(Math.min(i / P.fps, d)); pts.push(...posedVertices(root)); }
    } else pts = posedVertices(root);
  }
  pose(P.t);
  if (P.frame !== 'clip') pts = worldCorners(root);

  const box = new THREE.Box3().setFromPoints(pts);
  const center = box.getCenter(new THREE.Vector3());
  const radius = Math.max(box.getSize(new THREE.Vector3()).length() * 0.5, 1e-4);
  const dir = new THREE.Vector3(1, 1, 1).normalize();
  const camera = new THREE.OrthographicCamera(-1, 1, 1, -1, radius * 0.01, radius * 10);
  camera.position.copy(center).addScaledVector(dir, radius * 4);
  camera.lookAt(center);
  camera.updateMatrixWorld(true);
  const xs = [], ys = [];
  for (const p of pts) { const v = p.clone().applyMatrix4(camera.matrixWorldInverse); xs.push(v.x); ys.push(v.y); }
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (let i = 0; i < xs.length; i++) { x0 = Math.min(x0, xs[i]); x1 = Math.max(x1, xs[i]); y0 = Math.min(y0, ys[i]); y1 = Math.max(y1, ys[i]); }
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  const half = P.frame === 'clip' ? Math.max(x1 - x0, y1 - y0) / 2 / 0.9 : Math.max(x1 - x0, y1 - y0) * 1.08 / 2;
  Object.assign(camera, { left: cx - half, right: cx + half, top: cy + half, bottom: cy - half });
  camera.updateProjectionMatrix();

  renderer.render(scene, camera);
  const gl = renderer.getContext();
  gl.finish();
  // Joint positions on screen (pixels, y down), for reading which limb differs.
  const joints = {};
  root.traverse((o) => {
    if (!o.isBone) return;
    const w = o.getWorldPosition(new THREE.Vector3()).project(camera);
    joints[o.name] = [+((w.x + 1) / 2 * P.size).toFixed(2), +((1 - w.y) / 2 * P.size).toFixed(2)];
  });
  return {
    ok: true, ...P, three: THREE.REVISION, png: canvas.toDataURL('image/png'), glError: gl.getError(),
    clipDuration: clip ? clip.duration : null, nFramePoints: pts.length,
    window: { cx, cy, half }, joints,
  };
}

window.__mask = run().catch((e) => ({ ok: false, error: String((e && e.stack) || e) }));
