// three.js as a rewriter of our files: GLTFLoader reads IN, GLTFExporter writes OUT (.gltf or .glb), as an app
// built on three.js saves a scene it loaded. Usage: node three_rewrite.mjs IN OUT
import { readFile, writeFile } from "node:fs/promises";
import * as THREE from "three";
import { GLTFExporter } from "three/examples/jsm/exporters/GLTFExporter.js";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";

globalThis.self = globalThis;  // GLTFLoader looks for URL on self, as in a browser
globalThis.ProgressEvent ??= class { constructor(type, init) { Object.assign(this, { type, ...init }); } };
globalThis.FileReader = class {  // node has Blob but not FileReader, which GLTFExporter uses
    readAsArrayBuffer(blob) { blob.arrayBuffer().then((data) => { this.result = data; this.onloadend?.(); }); }
    readAsDataURL(blob) {
        blob.arrayBuffer().then((data) => {
            this.result = `data:${blob.type || "application/octet-stream"};base64,${Buffer.from(data).toString("base64")}`;
            this.onloadend?.();
        });
    }
};
const [input, output] = process.argv.slice(2);
const data = await readFile(input);
const original = console.error;
console.error = () => {};  // node has no image decoder: textures are not loaded, so not written back
const gltf = await new GLTFLoader().parseAsync(data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength), "");
console.error = original;
const binary = output.toLowerCase().endsWith(".glb");
const result = await new GLTFExporter().parseAsync(gltf.scene, { binary, animations: gltf.animations });
await writeFile(output, binary ? Buffer.from(result) : JSON.stringify(result));
