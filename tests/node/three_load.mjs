// A third-party glTF reader for the export tests: three.js's GLTFLoader, run in node.
// Usage: node three_load.mjs FILE T1 T2 ...  -> JSON on stdout: the lights and the camera three.js builds, the
// animation clips, and every light's world position after an AnimationMixer has played the clips to each Ti.
import { readFile } from "node:fs/promises";
import * as THREE from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";

const [file, ...times] = process.argv.slice(2);
const data = await readFile(file);
globalThis.self = globalThis;  // GLTFLoader looks for URL on self, as in a browser
globalThis.ProgressEvent ??= class { constructor(type, init) { Object.assign(this, { type, ...init }); } };
const original = console.error;
console.error = () => {};  // node has no image decoder: the ground's texture is the one thing not loaded
const gltf = await new GLTFLoader().parseAsync(data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength), "");
console.error = original;

const scene = gltf.scene;
const lights = [];
scene.traverse((object) => { if (object.isLight) lights.push(object); });
const position = (object) => object.getWorldPosition(new THREE.Vector3()).toArray();
const camera = gltf.cameras[0];
scene.updateMatrixWorld(true);
const mixer = new THREE.AnimationMixer(scene);
for (const clip of gltf.animations) mixer.clipAction(clip).play();
const sampled = times.map((t) => {
    mixer.setTime(Number(t));
    scene.updateMatrixWorld(true);
    return Object.fromEntries(lights.filter((l) => l.isPointLight).map((l) => [l.name, position(l)]));
});
console.log(JSON.stringify({
    lights: lights.map((l) => ({ name: l.name, type: l.type, intensity: l.intensity, distance: l.distance,
                                 decay: l.decay, color: l.color.toArray() })),
    camera: camera && { fov: camera.fov, near: camera.near, far: camera.far, position: position(camera) },
    animations: gltf.animations.map((clip) => ({ name: clip.name, duration: clip.duration,
                                                 tracks: clip.tracks.map((track) => track.name) })),
    sampled,
}));
