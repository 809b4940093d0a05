"use strict";
// lighteditor's web page: the tutorial's forward shading in WebGL2, the preset's lights, a panel to tune them.
// Everything the page needs is in this file: the preset, the ground texture (a data URI) and the shaders (GLSL ES
// 3.00 made from the desktop ones by lighteditor/interop/web_shaders.py). Text from the preset only ever goes into
// textContent, value and JSON: never into markup.
(() => {
  const data = JSON.parse(document.getElementById("lighteditor-data").textContent);
  const preset = data.preset;  // the document, edited in place and downloaded as it stands
  const $ = (id) => document.getElementById(id);
  const canvas = $("view");
  const page = { ready: false, error: null, violations: [], drawn: 0, storage: null, limit: null };
  window.lighteditorPage = page;
  document.addEventListener("securitypolicyviolation", (e) => page.violations.push(e.violatedDirective));

  // A message above the canvas: `fail` for what stops the page, `say` for what the user can undo (too many lights).
  function say(text) {
    $("message").textContent = text;
    $("message").hidden = !text;
  }
  function fail(text) {
    page.error = text;
    say(text);
  }

  // ---------------------------------------------------------------- the URL's fragment: #t=2&size=640x400&paused
  function fragment() {
    // A part the page cannot use is named in the note above the canvas, never silently dropped.
    const pinned = { time: null, size: null, paused: false, ignored: [] };
    for (const raw of location.hash.replace(/^#/, "").split("&")) {
      if (!raw) continue;
      let part;
      try { part = decodeURIComponent(raw); } catch (error) { pinned.ignored.push(`${raw}: not valid %-encoding`); continue; }
      const at = part.indexOf("=");
      const key = at < 0 ? part : part.slice(0, at);
      const value = at < 0 ? undefined : part.slice(at + 1);
      if (key === "t" && value !== undefined && value.trim() !== "" && Number.isFinite(Number(value))) {
        pinned.time = Number(value);
      } else if (key === "t") {
        pinned.ignored.push(`${part}: t is a time in seconds, such as t=2`);
      } else if (key === "size" && /^\d{1,5}x\d{1,5}$/.test(value || "") &&
                 value.split("x").map(Number).every((n) => n >= 1 && n <= 8192)) {
        pinned.size = value.split("x").map(Number);
      } else if (key === "size") {
        pinned.ignored.push(`${part}: size is W x H device pixels, 1 to 8192 a side, such as size=640x400`);
      } else if (key === "paused" && value === undefined) {
        pinned.paused = true;
      } else {
        pinned.ignored.push(`${part}: not one of t=SECONDS, size=WxH, paused`);
      }
    }
    return pinned;
  }
  function note(lines) {
    $("note").textContent = lines.join("; ");
    $("note").hidden = !lines.length;
  }
  const pinned = fragment();

  // ---------------------------------------------------------------- camera maths, as lighteditor/camera.py in float64
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const norm = (a) => Math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  const unit = (a) => { const n = norm(a); return [a[0] / n, a[1] / n, a[2] / n]; };

  function viewBasis(camera) {
    const eye = camera.position;
    const forward = unit(sub(camera.target, eye));
    const right = unit(cross(forward, camera.up));
    return { eye, forward, right, up: cross(right, forward) };
  }

  // Row-major 4 x 4 as flat arrays of 16, acting on column vectors (camera.py's convention).
  function multiply(a, b) {
    const out = new Array(16).fill(0);
    for (let i = 0; i < 4; i++) {
      for (let j = 0; j < 4; j++) {
        let s = 0;
        for (let k = 0; k < 4; k++) s += a[4 * i + k] * b[4 * k + j];
        out[4 * i + j] = s;
      }
    }
    return out;
  }

  function lookAt(camera, origin) {
    const b = viewBasis(camera);
    const eye = sub(b.eye, origin);
    const rows = [b.right, b.up, scale(b.forward, -1)];
    const view = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
    for (let i = 0; i < 3; i++) {
      for (let j = 0; j < 3; j++) view[4 * i + j] = rows[i][j];
      view[4 * i + 3] = -(rows[i][0] * eye[0] + rows[i][1] * eye[1] + rows[i][2] * eye[2]);
    }
    return view;
  }

  function perspective(fovY, aspect, near, far) {
    const f = 1 / Math.tan((fovY * Math.PI / 180) / 2);
    const p = new Array(16).fill(0);
    p[0] = f / aspect;
    p[5] = f;
    p[10] = (far + near) / (near - far);
    p[11] = 2 * far * near / (near - far);
    p[14] = -1;
    return p;
  }

  // frame.py's frame_inputs, camera-relative: the eye is the GPU's origin.
  function frameInputs(time, size) {
    const camera = preset.camera;
    const origin = camera.position.slice();
    const groundWorld = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
    const g = sub(preset.ground.origin, origin);
    groundWorld[3] = g[0]; groundWorld[7] = g[1]; groundWorld[11] = g[2];
    const viewProjection = multiply(perspective(camera.fov_y, size[0] / size[1], camera.near, camera.far),
                                    lookAt(camera, origin));
    const lights = preset.point_lights.filter((light) => light.enabled);
    const positions = lights.map((light) => sub(positionAt(light, time), origin));
    return { size, origin, viewProjection, groundWorld, wvp: multiply(viewProjection, groundWorld), lights, positions,
             sun: unit(preset.sun.direction) };
  }

  // scene.motion_positions: position + normalize(axis) * amplitude * cos(speed * t + phase).
  function positionAt(light, time) {
    const m = light.motion;
    if (!m) return light.position;
    return add(light.position, scale(unit(m.axis), m.amplitude * Math.cos(m.speed * time + m.phase)));
  }

  // Column-major float32, as lighteditor.gpu.frame.gl_matrix writes a numpy matrix.
  function glMatrix(m) {
    const out = new Float32Array(16);
    for (let i = 0; i < 4; i++) for (let j = 0; j < 4; j++) out[4 * j + i] = m[4 * i + j];
    return out;
  }

  // ---------------------------------------------------------------- WebGL2
  const gl = canvas.getContext("webgl2", { alpha: false, antialias: false, depth: false, stencil: false,
                                            premultipliedAlpha: false, preserveDrawingBuffer: true });
  const STD140_FLOATS_PER_LIGHT = 16;  // light_storage.py's PointLight in std140
  let program = null;
  let programKey = "";
  let lightBuffer = null;
  let lightTexture = null;
  let groundTexture = null;
  let groundArray = null;

  // light_storage.capacity_for: a power of two, so adding a light rarely recompiles.
  const capacityFor = (count) => 2 ** Math.ceil(Math.log2(Math.max(count, 1)));
  const mostForCapacity = (limit) => (limit >= 1 ? 2 ** Math.floor(Math.log2(limit)) : 0);

  // Forward's upload=auto: the uniform block while the lights fit in it, else the float texture (three RGBA32F
  // texels a light), which holds as many lights as the browser's largest texture has texels in threes.
  function storageFor(count) {
    const block = mostForCapacity(Math.floor(gl.getParameter(gl.MAX_UNIFORM_BLOCK_SIZE) / (4 * STD140_FLOATS_PER_LIGHT)));
    const side = gl.getParameter(gl.MAX_TEXTURE_SIZE);
    const perRow = Math.min(1024, Math.floor(side / 3));
    const texture = perRow * side;
    page.limit = Math.max(block, texture);
    if (count <= block) return { name: "block", perRow };
    if (count <= texture) return { name: "texture", perRow };
    return null;
  }

  function compile(type, text) {
    const shader = gl.createShader(type);
    gl.shaderSource(shader, text);
    gl.compileShader(shader);
    if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) {
      throw new Error(`shader: ${gl.getShaderInfoLog(shader)}`);
    }
    return shader;
  }

  function withDefines(source, defines) {
    const cut = source.indexOf("\n") + 1;
    return source.slice(0, cut) + defines.map(([k, v]) => `#define ${k} ${v}\n`).join("") + source.slice(cut);
  }

  function programFor(storage, count) {
    const defines = [[storage.name === "block" ? "POINT_LIGHTS_IN_BLOCK" : "POINT_LIGHTS_IN_TEXTURE", "1"],
                     ["MAX_POINT_LIGHTS", String(capacityFor(count))], ["LIGHTS_PER_ROW", String(storage.perRow)]];
    const key = JSON.stringify(defines);
    if (key === programKey) return program;
    const made = gl.createProgram();
    const shaders = [compile(gl.VERTEX_SHADER, withDefines(data.shaders.vertex, defines)),
                     compile(gl.FRAGMENT_SHADER, withDefines(data.shaders.fragment, defines))];
    for (const shader of shaders) gl.attachShader(made, shader);
    gl.linkProgram(made);
    for (const shader of shaders) { gl.detachShader(made, shader); gl.deleteShader(shader); }  // the program keeps its code
    if (!gl.getProgramParameter(made, gl.LINK_STATUS)) throw new Error(`link: ${gl.getProgramInfoLog(made)}`);
    if (program) gl.deleteProgram(program);
    program = made;
    programKey = key;
    if (groundArray) {  // made again for the new program's attributes: the old one's buffers go with it
      gl.deleteVertexArray(groundArray);
      for (const buffer of groundArray.buffers) gl.deleteBuffer(buffer);
    }
    groundArray = null;
    return program;
  }

  // resources.ground_mesh_data: cells x cells quads, triangles (a, c, b), (b, c, d) per cell with a = (x, z),
  // b = (x + 1, z), c = (x, z + 1), wound counter-clockwise seen from +y.
  function groundVertexArray() {
    if (groundArray) return groundArray;
    const [w, d] = preset.ground.size;
    const cells = data.cells;
    const vertices = new Float32Array((cells + 1) * (cells + 1) * 8);
    for (let row = 0; row <= cells; row++) {
      for (let column = 0; column <= cells; column++) {
        const u = column / cells;
        const v = row / cells;
        vertices.set([u * w, 0, v * d, u, v, 0, 1, 0], (row * (cells + 1) + column) * 8);
      }
    }
    const indices = new Uint32Array(cells * cells * 6);
    for (let row = 0; row < cells; row++) {
      for (let column = 0; column < cells; column++) {
        const a = row * (cells + 1) + column;
        indices.set([a, a + cells + 1, a + 1, a + 1, a + cells + 1, a + cells + 2], (row * cells + column) * 6);
      }
    }
    groundArray = gl.createVertexArray();
    gl.bindVertexArray(groundArray);
    const buffer = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
    gl.bufferData(gl.ARRAY_BUFFER, vertices, gl.STATIC_DRAW);
    for (const [location, width, offset] of [[0, 3, 0], [1, 2, 3], [2, 3, 5]]) {
      gl.enableVertexAttribArray(location);
      gl.vertexAttribPointer(location, width, gl.FLOAT, false, 32, offset * 4);
    }
    const indexBuffer = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, indexBuffer);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, indices, gl.STATIC_DRAW);
    groundArray.count = indices.length;
    groundArray.buffers = [buffer, indexBuffer];
    gl.bindVertexArray(null);
    return groundArray;
  }

  function uploadLights(storage, frame) {
    const n = frame.lights.length;
    if (storage.name === "block") {
      const packed = new Float32Array(capacityFor(n) * STD140_FLOATS_PER_LIGHT);
      frame.lights.forEach((light, i) => {
        const o = i * STD140_FLOATS_PER_LIGHT;
        packed.set(light.color, o);
        packed[o + 3] = light.ambient_intensity;
        packed[o + 4] = light.diffuse_intensity;
        packed.set(frame.positions[i], o + 8);
        packed[o + 12] = light.attenuation.constant;
        packed[o + 13] = light.attenuation.linear;
        packed[o + 14] = light.attenuation.exp;
      });
      if (!lightBuffer) lightBuffer = gl.createBuffer();
      gl.bindBuffer(gl.UNIFORM_BUFFER, lightBuffer);
      gl.bufferData(gl.UNIFORM_BUFFER, packed, gl.DYNAMIC_DRAW);
      gl.uniformBlockBinding(program, gl.getUniformBlockIndex(program, "PointLightBlock"), 0);
      gl.bindBufferBase(gl.UNIFORM_BUFFER, 0, lightBuffer);
      return;
    }
    const perRow = storage.perRow;
    const rows = Math.max(1, Math.ceil(n / perRow));
    const texels = new Float32Array(rows * perRow * 12);
    frame.lights.forEach((light, i) => {
      const o = i * 12;
      texels.set(light.color, o);
      texels[o + 3] = light.ambient_intensity;
      texels.set(frame.positions[i], o + 4);
      texels[o + 7] = light.diffuse_intensity;
      texels[o + 8] = light.attenuation.constant;
      texels[o + 9] = light.attenuation.linear;
      texels[o + 10] = light.attenuation.exp;
    });
    if (!lightTexture) lightTexture = gl.createTexture();
    gl.activeTexture(gl.TEXTURE1);
    gl.bindTexture(gl.TEXTURE_2D, lightTexture);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA32F, 3 * perRow, rows, 0, gl.RGBA, gl.FLOAT, texels);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    gl.uniform1i(gl.getUniformLocation(program, "gPointLightTexels"), 1);
  }

  function setUniforms(frame) {
    const u = (name) => gl.getUniformLocation(program, name);
    gl.uniformMatrix4fv(u("gWVP"), false, glMatrix(frame.wvp));
    gl.uniformMatrix4fv(u("gWorld"), false, glMatrix(frame.groundWorld));
    const sun = preset.sun;
    gl.uniform3fv(u("gDirectionalLight.Base.Color"), sun.color);
    gl.uniform1f(u("gDirectionalLight.Base.AmbientIntensity"), sun.ambient_intensity);
    gl.uniform1f(u("gDirectionalLight.Base.DiffuseIntensity"), sun.diffuse_intensity);
    gl.uniform3fv(u("gDirectionalLight.Direction"), frame.sun);
    gl.uniform3fv(u("gEyeWorldPos"), [0, 0, 0]);
    gl.uniform1f(u("gMatSpecularIntensity"), preset.material.specular_intensity);
    gl.uniform1f(u("gSpecularPower"), preset.material.specular_power);
    gl.uniform1i(u("gNumPointLights"), frame.lights.length);
    gl.uniform1i(u("gSampler"), 0);
    // ground_point.glsl's ray: the pixel centre's, as reference.pixel_rays builds it
    const b = viewBasis(preset.camera);
    const tanHalf = Math.tan((preset.camera.fov_y * Math.PI / 180) / 2);
    gl.uniform2fv(u("gViewportSize"), frame.size);
    gl.uniform3fv(u("gRayForward"), b.forward);
    gl.uniform3fv(u("gRayRight"), scale(b.right, tanHalf * frame.size[0] / frame.size[1]));
    gl.uniform3fv(u("gRayUp"), scale(b.up, tanHalf));
    gl.uniform3fv(u("gGroundCorner"), sub(preset.ground.origin, frame.origin));
    gl.uniform2fv(u("gGroundSize"), preset.ground.size);
  }

  let time = pinned.time ?? 0;
  let playing = !pinned.paused;

  function draw() {
    if (!gl || !groundTexture || page.error) return;
    const size = [canvas.width, canvas.height];
    const frame = frameInputs(time, size);
    gl.viewport(0, 0, size[0], size[1]);
    gl.disable(gl.DEPTH_TEST);
    gl.disable(gl.BLEND);
    gl.enable(gl.CULL_FACE);
    gl.cullFace(gl.BACK);
    gl.frontFace(gl.CCW);
    gl.clearColor(0, 0, 0, 0);
    gl.clear(gl.COLOR_BUFFER_BIT);
    const storage = storageFor(frame.lights.length);
    page.tooMany = storage === null;
    if (storage === null) {
      say(`${frame.lights.length} point lights are more than this browser's WebGL2 holds (${page.limit} in a ` +
          "float texture of its largest size): mute some, or render with lighteditor's culled method");
      return;
    }
    say("");
    page.storage = storage.name;
    gl.useProgram(programFor(storage, frame.lights.length));
    uploadLights(storage, frame);
    setUniforms(frame);
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_2D, groundTexture);
    const ground = groundVertexArray();
    gl.bindVertexArray(ground);
    gl.drawElements(gl.TRIANGLES, ground.count, gl.UNSIGNED_INT, 0);
    gl.bindVertexArray(null);
    page.drawn += 1;
  }

  // ---------------------------------------------------------------- canvas size: pinned pixels or the window's width
  const ASPECT = data.aspect;  // the preset has none: the render command's default size's

  function fitCanvas() {
    const ratio = window.devicePixelRatio || 1;
    let size = pinned.size;
    if (!size) {
      const width = Math.max(1, Math.floor($("stage").clientWidth * ratio));
      size = [width, Math.max(1, Math.round(width * ASPECT[1] / ASPECT[0]))];
    }
    canvas.width = size[0];
    canvas.height = size[1];
    // A browser may give a smaller drawing buffer than the canvas asks for (its own area limit): the canvas then
    // takes the buffer's size, so the viewport, the picture and a read back all mean the same pixels.
    const notes = [...pinned.ignored];
    if (gl && (gl.drawingBufferWidth !== size[0] || gl.drawingBufferHeight !== size[1])) {
      notes.push(`this browser draws at most ${gl.drawingBufferWidth} x ${gl.drawingBufferHeight} here, not ` +
                 `${size[0]} x ${size[1]}: the canvas is that size`);
      size = [gl.drawingBufferWidth, gl.drawingBufferHeight];
      canvas.width = size[0];
      canvas.height = size[1];
    }
    note(notes);
    canvas.style.width = `${size[0] / ratio}px`;
    canvas.style.height = `${size[1] / ratio}px`;
  }

  // ---------------------------------------------------------------- animation: play/pause and the time slider
  const moving = preset.point_lights.filter((l) => l.motion && l.motion.speed !== 0 && l.motion.amplitude !== 0);
  const period = moving.length ? Math.max(...moving.map((l) => 2 * Math.PI / Math.abs(l.motion.speed))) : 20;
  $("time").max = String(Math.max(period, 1));

  function showTime() {
    // the slider's range grows to hold the time (a pinned t past the period, or playing on), so the slider and
    // the text always say the same moment
    if (time > Number($("time").max)) $("time").max = String(time);
    if (time < Number($("time").min)) $("time").min = String(time);
    $("time").value = String(time);
    $("time-text").textContent = `${time.toFixed(2)} s`;
    $("play").textContent = playing ? "Pause" : "Play";
  }

  let last = null;
  function tick(now) {
    if (playing) {
      if (last !== null) time += (now - last) / 1000;
      last = now;
      showTime();
      draw();
      requestAnimationFrame(tick);
    } else {
      last = null;
    }
  }
  const redraw = () => { if (!playing) draw(); };

  $("play").addEventListener("click", () => {
    playing = !playing;
    showTime();
    if (playing) requestAnimationFrame(tick);
  });
  $("time").addEventListener("input", () => { time = Number($("time").value); showTime(); redraw(); });

  // ---------------------------------------------------------------- orbit (drag), pan (right or shift drag), zoom (wheel)
  let drag = null;
  canvas.addEventListener("contextmenu", (e) => e.preventDefault());
  canvas.addEventListener("pointerdown", (e) => {
    drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey };
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener("pointerup", () => { drag = null; });
  canvas.addEventListener("pointermove", (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x;
    const dy = e.clientY - drag.y;
    drag.x = e.clientX;
    drag.y = e.clientY;
    const camera = preset.camera;
    const offset = sub(camera.position, camera.target);
    const distance = norm(offset);
    if (drag.pan) {
      const b = viewBasis(camera);
      const perPixel = 2 * distance * Math.tan(camera.fov_y * Math.PI / 360) / canvas.clientHeight;
      const move = add(scale(b.right, -dx * perPixel), scale(b.up, dy * perPixel));
      camera.position = add(camera.position, move);
      camera.target = add(camera.target, move);
    } else {
      // about the target as the editor's camera_control.orbit: yaw around the ground's +y, pitch kept short of the
      // poles, and `up` made +y (a preset's other up would turn the orbit about the wrong axis)
      const yaw = Math.atan2(offset[0], offset[2]) - dx * 0.01;
      const pitch = Math.min(Math.max(Math.asin(Math.min(1, Math.max(-1, offset[1] / distance))) + dy * 0.01,
                                      -1.55), 1.55);
      camera.position = add(camera.target, [distance * Math.cos(pitch) * Math.sin(yaw), distance * Math.sin(pitch),
                                            distance * Math.cos(pitch) * Math.cos(yaw)]);
      camera.up = [0, 1, 0];
    }
    redraw();
  });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    const camera = preset.camera;
    const offset = sub(camera.position, camera.target);
    const factor = Math.exp(Math.sign(e.deltaY) * 0.1);
    if (norm(offset) * factor > 1e-3) camera.position = add(camera.target, scale(offset, factor));
    redraw();
  }, { passive: false });

  // ---------------------------------------------------------------- the panel
  // What the preset format accepts (its schema and the loader's checks): finite float32 numbers, intensities
  // >= 0, an attenuation constant > 0, a direction that is not zero.
  const FLT_MAX = 3.4028234663852886e38;
  const finite = (v) => Number.isFinite(v) && Math.abs(v) <= FLT_MAX;
  const atLeastZero = (v) => finite(v) && v >= 0;
  const aboveZero = (v) => finite(v) && v > 0;

  // A number input bound to object()[key] (or object()[key][index]); a value the preset format refuses is marked
  // and not kept, so Download preset always writes a valid preset. Returns the function that shows the value again.
  function numberInput(parent, title, object, key, index, valid, nonZeroVector) {
    const input = document.createElement("input");
    input.type = "number";
    input.step = "any";
    input.setAttribute("aria-label", title);
    input.title = title;
    const read = () => (index === undefined ? object()[key] : object()[key][index]);
    input.value = String(read());
    input.addEventListener("input", () => {
      const value = input.valueAsNumber;
      let ok = valid(value);
      if (ok && nonZeroVector) {
        const vector = object()[key].slice();
        vector[index] = value;
        ok = norm(vector) > 0;
      }
      input.classList.toggle("bad", !ok);
      if (!ok) return;
      if (index === undefined) object()[key] = value; else object()[key][index] = value;
      redraw();
    });
    parent.append(input);
    return () => { input.value = String(read()); input.classList.remove("bad"); };
  }

  function fieldRow(parent, label) {
    const row = document.createElement("label");
    const text = document.createElement("span");
    text.textContent = label;
    row.append(text);
    parent.append(row);
    return row;
  }

  const numberField = (parent, label, object, key, valid) =>
    numberInput(fieldRow(parent, label), label, object, key, undefined, valid);

  // Three inputs on one row: a colour's r, g, b or a vector's x, y, z.
  function vectorFields(parent, label, object, key, valid, nonZero) {
    const row = fieldRow(parent, label);
    const axes = key === "color" ? ["r", "g", "b"] : ["x", "y", "z"];
    return axes.map((axis, i) => numberInput(row, `${label} ${axis}`, object, key, i, valid, nonZero));
  }

  const sunBox = $("sun");
  const sun = () => preset.sun;
  vectorFields(sunBox, "colour", sun, "color", atLeastZero);
  numberField(sunBox, "ambient", sun, "ambient_intensity", atLeastZero);
  numberField(sunBox, "diffuse", sun, "diffuse_intensity", atLeastZero);
  vectorFields(sunBox, "direction", sun, "direction", finite, true);

  const lights = preset.point_lights;
  const select = $("lights");
  lights.forEach((light, i) => {
    const option = document.createElement("option");
    option.value = String(i);
    option.textContent = light.name;
    select.append(option);
  });
  const lightBox = $("light");
  let chosen = 0;
  const current = () => lights[chosen];
  const attenuation = () => lights[chosen].attenuation;
  const refreshLight = [];
  if (lights.length) {
    const enabled = document.createElement("label");
    enabled.append(document.createTextNode("on"));
    const box = document.createElement("input");
    box.type = "checkbox";
    box.id = "light-enabled";
    box.addEventListener("change", () => { current().enabled = box.checked; redraw(); });
    enabled.append(box);
    lightBox.append(enabled);
    refreshLight.push(() => { box.checked = current().enabled; });
    refreshLight.push(...vectorFields(lightBox, "colour", current, "color", atLeastZero));
    refreshLight.push(numberField(lightBox, "ambient", current, "ambient_intensity", atLeastZero));
    refreshLight.push(numberField(lightBox, "diffuse", current, "diffuse_intensity", atLeastZero));
    refreshLight.push(...vectorFields(lightBox, "position", current, "position", finite));
    refreshLight.push(numberField(lightBox, "constant", attenuation, "constant", aboveZero));
    refreshLight.push(numberField(lightBox, "linear", attenuation, "linear", atLeastZero));
    refreshLight.push(numberField(lightBox, "exp", attenuation, "exp", atLeastZero));
  } else {
    lightBox.hidden = true;
  }
  function chooseLight(index) {
    chosen = index;
    $("light-name").textContent = lights.length ? lights[index].name : "";
    refreshLight.forEach((refresh) => refresh());
  }
  select.addEventListener("change", () => chooseLight(Number(select.value)));

  // ---------------------------------------------------------------- Download preset: the document as edited
  $("download").addEventListener("click", () => {
    const blob = new Blob([`${JSON.stringify(preset, null, 2)}\n`], { type: "application/json" });
    const link = document.createElement("a");
    link.href = URL.createObjectURL(blob);
    link.download = data.fileName;
    document.body.append(link);
    link.click();
    link.remove();
    setTimeout(() => URL.revokeObjectURL(link.href), 10000);
  });

  // ---------------------------------------------------------------- the tests' and the bench's hooks
  // pixels(): the canvas as it shows now (RGBA, bottom row first, base64); the drawing buffer is preserved, so the
  // last frame is there to read (a software GL takes seconds to draw hundreds of lights: no second draw for this).
  page.pixels = () => {
    const out = new Uint8Array(canvas.width * canvas.height * 4);
    gl.readPixels(0, 0, canvas.width, canvas.height, gl.RGBA, gl.UNSIGNED_BYTE, out);
    let text = "";
    for (let i = 0; i < out.length; i += 0x8000) text += String.fromCharCode.apply(null, out.subarray(i, i + 0x8000));
    return btoa(text);
  };
  // buffer(): the drawing buffer's size, which the canvas keeps to
  page.buffer = () => [gl.drawingBufferWidth, gl.drawingBufferHeight];
  // frameTimes(n): n draws, each waited for (a one-pixel read back), in milliseconds.
  page.frameTimes = (n) => {
    const one = new Uint8Array(4);
    const times = [];
    for (let i = 0; i < n; i++) {
      const start = performance.now();
      draw();
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, one);
      times.push(performance.now() - start);
    }
    return times;
  };
  page.matrices = (w, h) => { const f = frameInputs(time, [w, h]); return { vp: f.viewProjection, wvp: f.wvp }; };
  page.preset = preset;
  page.redraw = redraw;

  // ---------------------------------------------------------------- start: the texture, then the first frame
  document.title = `${preset.name} - lighteditor`;
  $("title").textContent = preset.name;
  chooseLight(0);
  fitCanvas();
  showTime();
  if (!pinned.size) window.addEventListener("resize", () => { fitCanvas(); redraw(); });
  window.addEventListener("error", (e) => fail(`error: ${e.message}`));
  if (!gl) {
    fail("This browser has no WebGL2: the page cannot draw the lights (the panel and Download still work).");
    page.ready = true;
    return;
  }
  const image = new Image();
  image.src = data.texture;
  image.decode().then(() => {
    groundTexture = gl.createTexture();
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_2D, groundTexture);
    // The texels as the file holds them: no colour conversion, no premultiplication, row 0 at v = 0.
    gl.pixelStorei(gl.UNPACK_COLORSPACE_CONVERSION_WEBGL, gl.NONE);
    gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, false);
    gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGB8, gl.RGB, gl.UNSIGNED_BYTE, image);
    for (const [name, value] of [[gl.TEXTURE_MIN_FILTER, gl.LINEAR], [gl.TEXTURE_MAG_FILTER, gl.LINEAR],
                                 [gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE], [gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE]]) {
      gl.texParameteri(gl.TEXTURE_2D, name, value);
    }
    try {
      draw();
    } catch (error) {
      fail(String(error.message || error));
    }
    page.ready = true;
    if (playing) requestAnimationFrame(tick);
  }).catch((error) => { fail(`the ground texture cannot be decoded: ${error}`); page.ready = true; });
})();
