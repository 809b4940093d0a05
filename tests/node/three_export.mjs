// A third-party glTF writer for the import tests: three.js's GLTFExporter, run in node.
// Usage: node three_export.mjs OUT_DIR  -> OUT_DIR/three.gltf, OUT_DIR/three.glb and OUT_DIR/expected.json
// (three.js's own world positions and directions of every light and of the camera, to check the import against).
import { writeFile } from "node:fs/promises";
import path from "node:path";
import * as THREE from "three";
import { GLTFExporter } from "three/examples/jsm/exporters/GLTFExporter.js";

// node has Blob but not FileReader, which GLTFExporter uses to assemble its buffers.
globalThis.FileReader = class {
    readAsArrayBuffer(blob) { blob.arrayBuffer().then((data) => { this.result = data; this.onloadend?.(); }); }
    readAsDataURL(blob) {
        blob.arrayBuffer().then((data) => {
            this.result = `data:${blob.type || "application/octet-stream"};base64,${Buffer.from(data).toString("base64")}`;
            this.onloadend?.();
        });
    }
};

const scene = new THREE.Scene();
scene.name = "three.js rig";

// A mesh, so the file has buffers like any real scene.
const floor = new THREE.Mesh(new THREE.BoxGeometry(20, 0.1, 20), new THREE.MeshStandardMaterial({ color: 0x808080 }));
floor.name = "floor";
scene.add(floor);

// A rotated, scaled rig holding a point light and a spot light.
const rig = new THREE.Group();
rig.name = "rig";
rig.position.set(2, 0, 3);
rig.rotation.set(0, Math.PI / 2, 0);
rig.scale.set(2, 2, 2);
scene.add(rig);

const bulb = new THREE.PointLight(0xff8000, 10, 30);
bulb.name = "bulb";
bulb.position.set(1, 2, 0);
rig.add(bulb);

const spot = new THREE.SpotLight(0x80c0ff, 5, 0, Math.PI / 6, 0.25);
spot.name = "spot";
spot.position.set(-1, 3, 1);
spot.target.position.set(0, 0, -1);
spot.add(spot.target);
rig.add(spot);

// Nested groups with a non-uniform scale and a rotation about x.
const outer = new THREE.Group();
outer.name = "outer";
outer.position.set(-4, 1, 0);
outer.scale.set(1, 3, 1);
scene.add(outer);
const inner = new THREE.Group();
inner.name = "inner";
inner.rotation.set(Math.PI / 4, 0, 0);
outer.add(inner);
const lamp = new THREE.PointLight(0xffffff, 2.5);  // no distance: no range
lamp.name = "lamp";
lamp.position.set(0, 1, 1);
inner.add(lamp);

// Two directional lights: the first is the sun, the second is dropped.
const key = new THREE.DirectionalLight(0xfff0e0, 3);
key.name = "key";
key.position.set(0, 10, 0);
key.rotation.set(-Math.PI / 3, Math.PI / 4, 0, "YXZ");
key.target.position.set(0, 0, -1);
key.add(key.target);
scene.add(key);
const fill = new THREE.DirectionalLight(0x4060ff, 0.5);
fill.name = "fill";
fill.target.position.set(0, 0, -1);
fill.add(fill.target);
scene.add(fill);

const camera = new THREE.PerspectiveCamera(50, 16 / 9, 0.1, 200);
camera.name = "viewer";
camera.position.set(3, 8, -12);
camera.lookAt(0, 0, 4);
scene.add(camera);

scene.updateMatrixWorld(true);
const vector = (v) => [v.x, v.y, v.z];
const world = (object) => vector(object.getWorldPosition(new THREE.Vector3()));
const forward = (object) => vector(new THREE.Vector3(0, 0, -1).transformDirection(object.matrixWorld));
const expected = {
    lights: Object.fromEntries([bulb, spot, lamp].map((light) => [light.name, {
        position: world(light), color: light.color.toArray(), intensity: light.intensity,
        range: light.distance > 0 ? light.distance : null }])),
    sun: { name: key.name, direction: forward(key), color: key.color.toArray(), intensity: key.intensity },
    camera: { position: world(camera), forward: forward(camera),
              up: vector(new THREE.Vector3(0, 1, 0).transformDirection(camera.matrixWorld)),
              fov: camera.fov, near: camera.near, far: camera.far },
};

const outDir = process.argv[2];
const exporter = new GLTFExporter();
const gltf = await exporter.parseAsync(scene, { binary: false });
await writeFile(path.join(outDir, "three.gltf"), JSON.stringify(gltf));
const glb = await exporter.parseAsync(scene, { binary: true });
await writeFile(path.join(outDir, "three.glb"), Buffer.from(glb));
await writeFile(path.join(outDir, "expected.json"), JSON.stringify(expected, null, 1));
