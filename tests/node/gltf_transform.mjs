// gltf-transform (@gltf-transform/core, extensions, functions) for the interop tests, run in node.
// Usage:
//   node gltf_transform.mjs write OUT_DIR   -> OUT_DIR/transform.glb, OUT_DIR/expected.json: a scene in physical
//       units as a DCC tool writes it (a 20,000 lux sun, 180 cd lamps with ranges, nested and rotated nodes, a
//       floor mesh 5 units below the lamps, a lamp under a node KHR_node_visibility hides, a camera), and
//       gltf-transform's own world positions and directions of every light and of the camera and the floor's
//       world bounds, to check the import against.
//   node gltf_transform.mjs prune IN OUT | center IN OUT | copy IN OUT   -> the file rewritten by that function
//       (copy: read and written back, e.g. a .glb to a .gltf with its buffer and images beside it).
import { writeFile } from "node:fs/promises";
import path from "node:path";
import { Document, NodeIO } from "@gltf-transform/core";
import { ALL_EXTENSIONS, KHRLightsPunctual, KHRNodeVisibility } from "@gltf-transform/extensions";
import { center, getBounds, prune } from "@gltf-transform/functions";

const io = new NodeIO().registerExtensions(ALL_EXTENSIONS);
const [command, ...args] = process.argv.slice(2);

function floorMesh(document, buffer) {
    // A 20 x 0.2 x 12 box's 8 corners, as two triangles on top: enough for accessor bounds and a viewer.
    const positions = new Float32Array([-10, -0.1, -6, 10, -0.1, -6, 10, -0.1, 6, -10, -0.1, 6,
                                        -10, 0.1, -6, 10, 0.1, -6, 10, 0.1, 6, -10, 0.1, 6]);
    const indices = new Uint16Array([4, 6, 5, 4, 7, 6, 0, 1, 2, 0, 2, 3]);
    const position = document.createAccessor("floor positions").setType("VEC3").setArray(positions).setBuffer(buffer);
    const index = document.createAccessor("floor indices").setType("SCALAR").setArray(indices).setBuffer(buffer);
    const material = document.createMaterial("floor").setBaseColorFactor([0.6, 0.6, 0.6, 1]).setRoughnessFactor(1);
    const primitive = document.createPrimitive().setAttribute("POSITION", position).setIndices(index)
        .setMaterial(material);
    return document.createMesh("floor").addPrimitive(primitive);
}

async function write(outDir) {
    const document = new Document();
    const buffer = document.createBuffer();
    const lights = document.createExtension(KHRLightsPunctual);
    const visibility = document.createExtension(KHRNodeVisibility).setRequired(true);  // as Godot 4 writes it
    const scene = document.createScene("gltf-transform rig");
    document.getRoot().setDefaultScene(scene);

    const floor = document.createNode("floor").setMesh(floorMesh(document, buffer)).setTranslation([0, -5, 0]);
    scene.addChild(floor);

    const sun = lights.createLight("sun").setType("directional").setIntensity(20000).setColor([1, 0.96, 0.9]);
    const sunNode = document.createNode("sun").setRotation([-0.3535534, 0.1464466, 0.3535534, 0.8535534])
        .setExtension("KHR_lights_punctual", sun);
    scene.addChild(sunNode);

    // A rig turned 90 degrees about y, scaled by 2, holding a lamp and a child group with another.
    const rig = document.createNode("rig").setTranslation([1, 0, 2]).setRotation([0, 0.7071068, 0, 0.7071068])
        .setScale([2, 2, 2]);
    scene.addChild(rig);
    const lamp = lights.createLight("lamp").setType("point").setIntensity(180).setRange(40).setColor([1, 0.8, 0.6]);
    rig.addChild(document.createNode("lamp").setTranslation([1, 0, 0]).setExtension("KHR_lights_punctual", lamp));
    const arm = document.createNode("arm").setTranslation([-2, 0.5, 1]).setRotation([0.3826834, 0, 0, 0.9238795]);
    rig.addChild(arm);
    const lamp2 = lights.createLight("reading").setType("point").setIntensity(60).setColor([0.8, 0.9, 1]);
    arm.addChild(document.createNode("reading").setTranslation([0, 0, 1]).setExtension("KHR_lights_punctual", lamp2));

    // A hidden group (KHR_node_visibility: false hides the node and its descendants) with a lamp in it.
    const hidden = document.createNode("hidden group").setTranslation([4, 0, -3])
        .setExtension("KHR_node_visibility", visibility.createVisibility().setVisible(false));
    scene.addChild(hidden);
    const ghost = lights.createLight("ghost").setType("point").setIntensity(500).setRange(30);
    hidden.addChild(document.createNode("ghost").setTranslation([0, 1, 0]).setExtension("KHR_lights_punctual", ghost));

    const camera = document.createCamera("viewer").setType("perspective").setYFov(0.8).setZNear(0.05).setZFar(300);
    // At (0, 6, 14), looking down 20 degrees towards -z.
    scene.addChild(document.createNode("viewer").setTranslation([0, 6, 14])
        .setRotation([-0.1736482, 0, 0, 0.9848078]).setCamera(camera));

    const expected = { lights: {}, sun: null, camera: null, floor: null };
    const direction = (node, local) => {
        const m = node.getWorldMatrix();
        const v = [0, 1, 2].map((row) => m[row] * local[0] + m[4 + row] * local[1] + m[8 + row] * local[2]);
        const length = Math.hypot(...v);
        return v.map((c) => c / length);
    };
    scene.traverse((node) => {
        const light = node.getExtension("KHR_lights_punctual");
        if (light && light.getType() === "point") {
            expected.lights[light.getName()] = { position: node.getWorldTranslation(), color: light.getColor(),
                                                 intensity: light.getIntensity(), range: light.getRange() };
        }
        if (light && light.getType() === "directional") {
            expected.sun = { direction: direction(node, [0, 0, -1]), color: light.getColor(),
                             intensity: light.getIntensity() };
        }
        if (node.getCamera()) {
            expected.camera = { position: node.getWorldTranslation(), forward: direction(node, [0, 0, -1]),
                                up: direction(node, [0, 1, 0]), yfov: 0.8, near: 0.05, far: 300 };
        }
    });
    expected.floor = getBounds(floor);
    expected.hidden = ["ghost"];
    await io.write(path.join(outDir, "transform.glb"), document);
    await writeFile(path.join(outDir, "expected.json"), JSON.stringify(expected, null, 1));
}

if (command === "write") {
    await write(args[0]);
} else if (["prune", "center", "copy"].includes(command)) {
    const document = await io.read(args[0]);
    if (command === "prune") await document.transform(prune());
    if (command === "center") await document.transform(center({ pivot: "below" }));
    await io.write(args[1], document);
} else {
    console.error(`unknown command ${command}: write OUT_DIR | prune IN OUT | center IN OUT | copy IN OUT`);
    process.exit(2);
}
