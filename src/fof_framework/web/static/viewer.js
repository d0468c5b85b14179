// The workcell's 3D view: a small self-contained WebGL1 renderer (no library, no build).
//
// It draws the scene that fof_framework/web/scene.py produces (SceneView.geometry()):
//   {objects: [{id, label, kind, group, pose: [x,y,z,qx,qy,qz,qw],
//               parts: [{shape: "box", size, offset, color} |
//                       {shape: "cylinder", radius, length, offset, color} |   // axis = local z
//                       {shape: "sphere", radius, offset, color} |
//                       {shape: "mesh", vertices: [x,y,z,...], indices: [...], offset, color}]}]}
// and moves the objects with SceneView.poses() ({id: pose}). Z is up (robotics convention).
//
// Usage:
//   const viewer = new WorkcellViewer(canvas);
//   if (!viewer.available) show(viewer.problem);
//   viewer.setScene(scene); viewer.updatePoses(poses);
//   viewer.highlight("vw:housing_1");          // an object id or a group (e.g. "vw:robot")
//   viewer.onPick((id, group) => ...);          // click; id = null on empty space
//
// Mouse: drag orbits, shift-drag (or right/middle drag) pans, wheel zooms, double-click
// frames the whole scene. Frames are drawn on demand only (nothing runs while idle).

const VERTEX_SHADER = `
attribute vec3 aPosition;
attribute vec3 aNormal;
attribute vec3 aGrow;     // direction that inflates the part uniformly (the outline pass)
uniform mat4 uViewProjection;
uniform mat4 uModel;
uniform float uInflate;   // metres to inflate by (0 except for the outline pass)
varying vec3 vNormal;
varying vec3 vWorld;
void main() {
  vec4 world = uModel * vec4(aPosition + uInflate * aGrow, 1.0);
  vWorld = world.xyz;
  // models are rigid (sizes are baked into the vertices), so w = 0 rotates the normal
  vNormal = (uModel * vec4(aNormal, 0.0)).xyz;
  gl_Position = uViewProjection * world;
}`;

const FRAGMENT_SHADER = `
precision mediump float;
uniform vec4 uColor;
uniform vec3 uLight;      // unit direction towards the light, world axes
uniform vec3 uEye;
uniform float uHighlight; // 0 or 1
uniform float uFlat;      // 1: unlit uColor (grid lines and the picking pass)
varying vec3 vNormal;
varying vec3 vWorld;
void main() {
  if (uFlat > 0.5) { gl_FragColor = uColor; return; }
  vec3 n = normalize(vNormal);
  // two-sided: a mesh with inconsistent winding is still lit on the side we see
  if (dot(n, uEye - vWorld) < 0.0) n = -n;
  float lambert = max(dot(n, uLight), 0.0);
  vec3 c = uColor.rgb * (0.35 + 0.65 * lambert);
  // highlighted: lighter and a little blue, the outline pass adds a ring around it
  c = mix(c, vec3(0.6, 0.85, 1.0), 0.35 * uHighlight);
  gl_FragColor = vec4(c, uColor.a);
}`;

const FOV = (45 * Math.PI) / 180;
const BACKGROUND = [0.95, 0.96, 0.97, 1];
const OUTLINE = [0.1, 0.5, 1.0, 1];
const OUTLINE_PIXELS = 2.5;
const FLOATS_PER_VERTEX = 9; // position, normal, grow direction (interleaved)
const CREASE_COS = Math.cos((40 * Math.PI) / 180); // sharper mesh edges keep flat normals

// ------------------------------------------------------------------ 4x4 matrices
// Column-major Float32Arrays, as WebGL expects.

function multiply(a, b) {
  const out = new Float32Array(16);
  for (let c = 0; c < 4; c++) {
    for (let r = 0; r < 4; r++) {
      out[c * 4 + r] = a[r] * b[c * 4] + a[4 + r] * b[c * 4 + 1] + a[8 + r] * b[c * 4 + 2] + a[12 + r] * b[c * 4 + 3];
    }
  }
  return out;
}

// [x, y, z, qx, qy, qz, qw] -> rigid transform.
function poseMatrix(pose) {
  const p = Array.isArray(pose) && pose.length === 7 ? pose : [0, 0, 0, 0, 0, 0, 1];
  let [x, y, z, w] = [p[3], p[4], p[5], p[6]];
  const norm = Math.hypot(x, y, z, w) || 1;
  x /= norm; y /= norm; z /= norm; w /= norm;
  return new Float32Array([
    1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y), 0,
    2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x), 0,
    2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y), 0,
    p[0], p[1], p[2], 1,
  ]);
}

function perspective(fovy, aspect, near, far) {
  const f = 1 / Math.tan(fovy / 2);
  const nf = 1 / (near - far);
  return new Float32Array([f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0]);
}

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const normalize = (a) => { const l = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / l, a[1] / l, a[2] / l]; };

function lookAt(eye, target, up) {
  const f = normalize(sub(target, eye));
  const s = normalize(cross(f, up));
  const u = cross(s, f);
  return new Float32Array([s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0,
    -dot(s, eye), -dot(u, eye), dot(f, eye), 1]);
}

function transformPoint(m, p) {
  return [m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12],
    m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13],
    m[2] * p[0] + m[6] * p[1] + m[10] * p[2] + m[14]];
}

// ------------------------------------------------------------------ tessellation
// Every part becomes non-indexed triangles [x,y,z, nx,ny,nz, gx,gy,gz, ...]: no 16-bit
// index limit, and mesh corners can carry per-face normals where edges are sharp. The
// grow direction g moves every surface out by the same distance (for a box the corner
// signs, for a cylinder radial plus ±z), so the outline ring has no cracks at edges.

function boxTriangles(size) {
  const h = size.map((s) => s / 2);
  const out = [];
  for (let axis = 0; axis < 3; axis++) {
    for (const sign of [-1, 1]) {
      const u = (axis + 1) % 3, v = (axis + 2) % 3; // the face's in-plane axes
      const n = [0, 0, 0];
      n[axis] = sign;
      const quad = sign > 0 ? [[-1, -1], [1, -1], [1, 1], [-1, 1]] : [[-1, -1], [-1, 1], [1, 1], [1, -1]];
      for (const k of [0, 1, 2, 0, 2, 3]) {
        const g = [0, 0, 0];
        g[axis] = sign; g[u] = quad[k][0]; g[v] = quad[k][1];
        out.push(g[0] * h[0], g[1] * h[1], g[2] * h[2], ...n, ...g);
      }
    }
  }
  return out;
}

function cylinderTriangles(radius, length, segments = 32) {
  const out = [];
  const h = length / 2;
  for (let i = 0; i < segments; i++) {
    const a0 = (i / segments) * 2 * Math.PI, a1 = ((i + 1) / segments) * 2 * Math.PI;
    const [c0, s0, c1, s1] = [Math.cos(a0), Math.sin(a0), Math.cos(a1), Math.sin(a1)];
    // one rim vertex: position, normal n, grow (radial, ±z)
    const rim = (c, s, z, n) => [radius * c, radius * s, z * h, ...n, c, s, z];
    const side0 = [c0, s0, 0], side1 = [c1, s1, 0];
    out.push(...rim(c0, s0, -1, side0), ...rim(c1, s1, -1, side1), ...rim(c1, s1, 1, side1));
    out.push(...rim(c0, s0, -1, side0), ...rim(c1, s1, 1, side1), ...rim(c0, s0, 1, side0));
    const up = [0, 0, 1], down = [0, 0, -1];
    out.push(0, 0, h, ...up, 0, 0, 1, ...rim(c0, s0, 1, up), ...rim(c1, s1, 1, up)); // top cap
    out.push(0, 0, -h, ...down, 0, 0, -1, ...rim(c1, s1, -1, down), ...rim(c0, s0, -1, down));
  }
  return out;
}

function sphereTriangles(radius, rings = 14, segments = 24) {
  const point = (i, j) => {
    const t = (i / rings) * Math.PI, p = (j / segments) * 2 * Math.PI;
    const n = [Math.sin(t) * Math.cos(p), Math.sin(t) * Math.sin(p), Math.cos(t)];
    return [n[0] * radius, n[1] * radius, n[2] * radius, ...n, ...n];
  };
  const out = [];
  for (let i = 0; i < rings; i++) {
    for (let j = 0; j < segments; j++) {
      const a = point(i, j), b = point(i + 1, j), c = point(i + 1, j + 1), d = point(i, j + 1);
      out.push(...a, ...b, ...c, ...a, ...c, ...d);
    }
  }
  return out;
}

// Smooth normals, except across edges sharper than the crease angle (a box-like mesh keeps
// flat faces, a decimated Panda link stays smooth). The grow direction is the uncreased
// vertex normal, so the outline does not crack at the creases.
function meshTriangles(vertices, indices) {
  const nv = Math.floor(vertices.length / 3), nf = Math.floor(indices.length / 3);
  const faceNormals = new Float32Array(nf * 3), faceArea = new Float32Array(nf);
  const vertexNormals = new Float32Array(nv * 3);
  const adjacency = Array.from({ length: nv }, () => []);
  const vertex = (i) => [vertices[3 * i], vertices[3 * i + 1], vertices[3 * i + 2]];
  const faceNormal = (f) => [faceNormals[3 * f], faceNormals[3 * f + 1], faceNormals[3 * f + 2]];
  for (let f = 0; f < nf; f++) {
    const corners = [indices[3 * f], indices[3 * f + 1], indices[3 * f + 2]];
    if (corners.some((i) => !(i >= 0 && i < nv))) continue;
    const a = vertex(corners[0]);
    const n = cross(sub(vertex(corners[1]), a), sub(vertex(corners[2]), a));
    const len = Math.hypot(n[0], n[1], n[2]);
    if (len < 1e-18) continue; // degenerate: not drawn, not averaged
    faceNormals.set([n[0] / len, n[1] / len, n[2] / len], 3 * f);
    faceArea[f] = len;
    for (const i of corners) {
      adjacency[i].push(f);
      for (let k = 0; k < 3; k++) vertexNormals[3 * i + k] += n[k]; // area-weighted
    }
  }
  const out = [];
  for (let f = 0; f < nf; f++) {
    if (faceArea[f] === 0) continue;
    const own = faceNormal(f);
    for (let c = 0; c < 3; c++) {
      const i = indices[3 * f + c];
      let n = [0, 0, 0];
      for (const g of adjacency[i]) {
        const other = faceNormal(g);
        // opposite-wound neighbours count too (|cos|), so bad winding does not crease
        const cos = dot(own, other);
        if (Math.abs(cos) < CREASE_COS) continue;
        const s = (cos < 0 ? -1 : 1) * faceArea[g];
        n = [n[0] + s * other[0], n[1] + s * other[1], n[2] + s * other[2]];
      }
      const grow = normalize([vertexNormals[3 * i], vertexNormals[3 * i + 1], vertexNormals[3 * i + 2]]);
      out.push(...vertex(i), ...normalize(n), ...grow);
    }
  }
  return out;
}

function partTriangles(part) {
  const num = (v, fallback = 0) => (Number.isFinite(v) ? v : fallback);
  switch (part.shape) {
    case "box": return Array.isArray(part.size) ? boxTriangles(part.size.slice(0, 3).map((s) => num(s))) : [];
    case "cylinder": return cylinderTriangles(num(part.radius), num(part.length));
    case "sphere": return sphereTriangles(num(part.radius));
    case "mesh": return Array.isArray(part.vertices) && Array.isArray(part.indices) ? meshTriangles(part.vertices, part.indices) : [];
    default: return []; // unknown shapes are skipped, not fatal
  }
}

// ------------------------------------------------------------------ the viewer

export class WorkcellViewer {
  constructor(canvas) {
    this.canvas = canvas;
    this.available = false;
    this.problem = null;
    this.objects = [];          // {id, group, label, kind, parts, model, box, pickColor}
    this._byId = new Map();
    this._highlight = null;
    this._pickCallback = null;
    this._frame = 0;
    this._scene = null;
    this._poses = {};           // the latest pose of every object, to rebuild after a context loss
    this._camera = { target: [0, 0, 0], distance: 3, yaw: -2.2, pitch: 0.5 };
    try {
      this._initGL();
      this._bindInput();
      if (typeof ResizeObserver !== "undefined") {
        this._resizeObserver = new ResizeObserver(() => this.resize());
        this._resizeObserver.observe(canvas);
      }
      canvas.addEventListener("webglcontextlost", (event) => {
        event.preventDefault(); // allows the browser to restore the context
        this.available = false;
        this.problem = "WebGL unavailable: the context was lost";
      });
      canvas.addEventListener("webglcontextrestored", () => {
        try {
          this.objects = []; // their buffers went with the old context
          this._initGL();
          const poses = this._poses;
          if (this._scene) this.setScene(this._scene, { keepCamera: true });
          this.updatePoses(poses);
        } catch (error) {
          this.problem = `WebGL unavailable: ${error.message || error}`;
        }
      });
      this.resize();
    } catch (error) {
      this.available = false;
      this.problem = `WebGL unavailable: ${error && error.message ? error.message : error}`;
    }
  }

  _initGL() {
    const options = { antialias: true, alpha: false, depth: true, stencil: true };
    const gl = this.canvas.getContext("webgl", options) || this.canvas.getContext("experimental-webgl", options);
    if (!gl) throw new Error("the browser gives no WebGL context (disabled, or no GPU/software renderer)");
    this.gl = gl;
    const compile = (type, source) => {
      const shader = gl.createShader(type);
      gl.shaderSource(shader, source);
      gl.compileShader(shader);
      if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(shader));
      return shader;
    };
    const program = gl.createProgram();
    gl.attachShader(program, compile(gl.VERTEX_SHADER, VERTEX_SHADER));
    gl.attachShader(program, compile(gl.FRAGMENT_SHADER, FRAGMENT_SHADER));
    gl.linkProgram(program);
    if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(program));
    this._program = program;
    this._attr = {
      position: gl.getAttribLocation(program, "aPosition"),
      normal: gl.getAttribLocation(program, "aNormal"),
      grow: gl.getAttribLocation(program, "aGrow"),
    };
    this._uniform = {};
    for (const name of ["uViewProjection", "uModel", "uColor", "uLight", "uEye", "uHighlight", "uFlat", "uInflate"]) {
      this._uniform[name] = gl.getUniformLocation(program, name);
    }
    // the outline needs a stencil buffer; without one, highlighting only tints
    this._hasStencil = Boolean((gl.getContextAttributes() || {}).stencil);
    this._grid = null;
    this._pickTarget = null;
    this.available = true;
    this.problem = null;
  }

  // Builds the GPU buffers of a geometry() scene (replacing the previous one).
  setScene(scene, { keepCamera = false } = {}) {
    this._scene = scene;
    this._poses = {};
    if (!this.available) return;
    const gl = this.gl;
    for (const obj of this.objects) for (const part of obj.parts) gl.deleteBuffer(part.buffer);
    this.objects = [];
    this._byId = new Map();
    const list = scene && Array.isArray(scene.objects) ? scene.objects : [];
    list.forEach((item, index) => {
      const obj = {
        id: String(item.id), group: item.group ?? item.id, label: item.label ?? item.id, kind: item.kind,
        parts: [], model: poseMatrix(item.pose), box: null,
        // picking colour: index + 1 in 24 bits (0 = background)
        pickColor: [((index + 1) & 255) / 255, (((index + 1) >> 8) & 255) / 255, (((index + 1) >> 16) & 255) / 255, 1],
      };
      for (const part of Array.isArray(item.parts) ? item.parts : []) {
        const data = partTriangles(part);
        if (!data.length) continue;
        const local = poseMatrix(part.offset);
        const buffer = gl.createBuffer();
        gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
        gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(data), gl.STATIC_DRAW);
        const color = Array.isArray(part.color) && part.color.length >= 3 ? [...part.color.slice(0, 3), part.color[3] ?? 1] : [0.7, 0.7, 0.7, 1];
        obj.parts.push({ buffer, count: data.length / FLOATS_PER_VERTEX, local, world: multiply(obj.model, local), color });
        obj.box = growBox(obj.box, data, local); // object-frame bounds, for framing the view
      }
      this.objects.push(obj);
      this._byId.set(obj.id, obj);
    });
    this._deleteGrid(); // rebuilt to the new bounds
    if (!keepCamera) this.frameAll();
    this.requestRender();
  }

  // Moves objects: {id: [x,y,z,qx,qy,qz,qw]}; unknown ids are ignored.
  updatePoses(poses) {
    if (!poses || typeof poses !== "object") return;
    Object.assign(this._poses, poses);
    if (!this.available) return;
    for (const [id, pose] of Object.entries(poses)) {
      const obj = this._byId.get(id);
      if (!obj) continue;
      obj.model = poseMatrix(pose);
      for (const part of obj.parts) part.world = multiply(obj.model, part.local);
    }
    this.requestRender();
  }

  // Emphasises an object id, or every object of a group (e.g. all links of "vw:robot").
  highlight(id) {
    this._highlight = id ?? null;
    this.requestRender();
  }

  // callback(id, group) on a click (not a drag); id and group are null on empty space.
  onPick(callback) {
    this._pickCallback = typeof callback === "function" ? callback : null;
  }

  // Follows the canvas's CSS size at the device's pixel ratio (crisp on HiDPI screens).
  resize() {
    if (!this.available || !this.canvas.clientWidth || !this.canvas.clientHeight) return; // hidden
    const ratio = window.devicePixelRatio || 1;
    const width = Math.round(this.canvas.clientWidth * ratio);
    const height = Math.round(this.canvas.clientHeight * ratio);
    if (this.canvas.width !== width || this.canvas.height !== height) {
      this.canvas.width = width;
      this.canvas.height = height;
      this._deletePickTarget(); // sized to the canvas; rebuilt on the next pick
    }
    this.requestRender();
  }

  // Places the camera so that the whole scene is in view.
  frameAll() {
    const box = this._sceneBox();
    const cam = this._camera;
    if (!box) { cam.target = [0, 0, 0]; cam.distance = 3; this.requestRender(); return; }
    cam.target = boxCentre(box);
    // look at the robot across the workcell (as someone standing in front of it would),
    // a little from the side and from above
    const robot = this.objects.find((obj) => obj.kind === "robot");
    const base = robot ? transformPoint(robot.model, [0, 0, 0]) : null;
    const away = base ? [cam.target[0] - base[0], cam.target[1] - base[1]] : [0, 0];
    cam.yaw = (Math.hypot(...away) > 1e-3 ? Math.atan2(away[1], away[0]) : 0) - 0.6;
    cam.pitch = 0.7;
    // the nearest distance at which every corner of the scene box is inside the frustum
    const forward = normalize(sub(cam.target, this._eye()));
    const right = normalize(cross(forward, [0, 0, 1]));
    const up = cross(right, forward);
    const tanV = Math.tan(FOV / 2), tanH = tanV * (this.canvas.width / Math.max(1, this.canvas.height));
    let distance = 0.1;
    for (const corner of boxCorners(box)) {
      const c = sub(corner, cam.target);
      const need = Math.max(Math.abs(dot(c, right)) / tanH, Math.abs(dot(c, up)) / tanV) - dot(c, forward);
      distance = Math.max(distance, need);
    }
    cam.distance = distance * 1.08; // a margin around the scene
    this.requestRender();
  }

  // Draws once on the next animation frame, however often it is asked for.
  requestRender() {
    if (!this.available || this._frame) return;
    this._frame = requestAnimationFrame(() => { this._frame = 0; this._draw(); });
  }

  dispose() {
    if (this._resizeObserver) this._resizeObserver.disconnect();
    if (this._frame) cancelAnimationFrame(this._frame);
    if (this.available) {
      for (const obj of this.objects) for (const part of obj.parts) this.gl.deleteBuffer(part.buffer);
      this._deleteGrid();
      this._deletePickTarget();
    }
    this.objects = [];
    this._byId = new Map();
  }

  // -------------------------------------------------------------- drawing

  _eye() {
    const { target, distance, yaw, pitch } = this._camera;
    return [target[0] + distance * Math.cos(pitch) * Math.cos(yaw),
      target[1] + distance * Math.cos(pitch) * Math.sin(yaw),
      target[2] + distance * Math.sin(pitch)];
  }

  _viewProjection() {
    const eye = this._eye();
    const d = this._camera.distance;
    const aspect = this.canvas.width / Math.max(1, this.canvas.height);
    return multiply(perspective(FOV, aspect, d * 0.01, d * 100), lookAt(eye, this._camera.target, [0, 0, 1]));
  }

  _draw(pick = false) {
    const gl = this.gl, u = this._uniform;
    gl.viewport(0, 0, this.canvas.width, this.canvas.height);
    gl.clearColor(...(pick ? [0, 0, 0, 0] : BACKGROUND));
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.disable(gl.CULL_FACE); // meshes are not guaranteed to be closed or consistently wound
    gl.useProgram(this._program);
    const eye = this._eye();
    gl.uniformMatrix4fv(u.uViewProjection, false, this._viewProjection());
    gl.uniform3fv(u.uEye, eye);
    // light from above, turned a little towards the camera: tops are brightest (z up
    // reads at a glance) and the faces we look at are never only ambient
    const toEye = normalize(sub(eye, this._camera.target));
    gl.uniform3fv(u.uLight, normalize([toEye[0] * 0.5 + 0.15, toEye[1] * 0.5 + 0.1, 1]));
    gl.uniform1f(u.uFlat, pick ? 1 : 0);
    gl.uniform1f(u.uInflate, 0);
    for (const location of Object.values(this._attr)) if (location >= 0) gl.enableVertexAttribArray(location);
    if (!pick) this._drawGrid();
    // opaque parts first, then translucent ones blended over them without depth writes
    const translucent = [], lit = [];
    gl.disable(gl.BLEND);
    for (const obj of this.objects) {
      const on = !pick && this._isHighlighted(obj);
      if (on) lit.push(obj);
      gl.uniform1f(u.uHighlight, on ? 1 : 0);
      for (const part of obj.parts) {
        if (!pick && part.color[3] < 0.999) { translucent.push([part, on]); continue; }
        this._drawPart(part, pick ? obj.pickColor : part.color);
      }
    }
    if (translucent.length) {
      gl.enable(gl.BLEND);
      gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
      gl.depthMask(false);
      for (const [part, on] of translucent) {
        gl.uniform1f(u.uHighlight, on ? 1 : 0);
        this._drawPart(part, part.color);
      }
      gl.depthMask(true);
      gl.disable(gl.BLEND);
    }
    if (lit.length && this._hasStencil) this._drawOutline(lit, eye);
  }

  _isHighlighted(obj) {
    return this._highlight !== null && (obj.id === this._highlight || obj.group === this._highlight);
  }

  // A ring around the highlighted objects, visible even where others hide them: their
  // silhouette goes into the stencil, then the inflated parts are drawn outside it.
  _drawOutline(objects, eye) {
    const gl = this.gl, u = this._uniform;
    gl.disable(gl.DEPTH_TEST);
    gl.enable(gl.STENCIL_TEST);
    gl.clear(gl.STENCIL_BUFFER_BIT);
    gl.uniform1f(u.uFlat, 1);
    gl.colorMask(false, false, false, false);
    gl.stencilFunc(gl.ALWAYS, 1, 0xff);
    gl.stencilOp(gl.KEEP, gl.KEEP, gl.REPLACE);
    for (const obj of objects) for (const part of obj.parts) this._drawPart(part, OUTLINE);
    gl.colorMask(true, true, true, true);
    gl.stencilFunc(gl.NOTEQUAL, 1, 0xff);
    gl.stencilOp(gl.KEEP, gl.KEEP, gl.KEEP);
    // metres per pixel at the object's distance, so the ring is OUTLINE_PIXELS wide
    const perPixel = (2 * Math.tan(FOV / 2)) / Math.max(1, this.canvas.height);
    const ratio = window.devicePixelRatio || 1;
    for (const obj of objects) {
      const d = Math.hypot(...sub(transformPoint(obj.model, boxCentre(obj.box)), eye));
      gl.uniform1f(u.uInflate, OUTLINE_PIXELS * ratio * perPixel * d);
      for (const part of obj.parts) this._drawPart(part, OUTLINE);
    }
    gl.uniform1f(u.uInflate, 0);
    gl.uniform1f(u.uFlat, 0);
    gl.disable(gl.STENCIL_TEST);
    gl.enable(gl.DEPTH_TEST);
  }

  _bindVertices(buffer) {
    const gl = this.gl, stride = FLOATS_PER_VERTEX * 4;
    gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
    const { position, normal, grow } = this._attr;
    if (position >= 0) gl.vertexAttribPointer(position, 3, gl.FLOAT, false, stride, 0);
    if (normal >= 0) gl.vertexAttribPointer(normal, 3, gl.FLOAT, false, stride, 12);
    if (grow >= 0) gl.vertexAttribPointer(grow, 3, gl.FLOAT, false, stride, 24);
  }

  _drawPart(part, color) {
    const gl = this.gl;
    gl.uniformMatrix4fv(this._uniform.uModel, false, part.world);
    gl.uniform4fv(this._uniform.uColor, color);
    this._bindVertices(part.buffer);
    gl.drawArrays(gl.TRIANGLES, 0, part.count);
  }

  // A ground grid at z = 0 (10 cm cells, darker every metre) under the scene's footprint.
  _drawGrid() {
    const gl = this.gl, u = this._uniform;
    if (!this._grid) {
      const box = this._sceneBox() || { min: [-1, -1, 0], max: [1, 1, 0] };
      const z = Math.min(0, box.min[2]);
      const lo = [Math.floor(box.min[0] - 0.5), Math.floor(box.min[1] - 0.5)];
      const hi = [Math.ceil(box.max[0] + 0.5), Math.ceil(box.max[1] + 0.5)];
      const minor = [], major = [];
      const line = (list, a, b) => list.push(...a, 0, 0, 1, 0, 0, 0, ...b, 0, 0, 1, 0, 0, 0);
      for (let i = Math.round(lo[0] * 10); i <= Math.round(hi[0] * 10); i++) {
        line(i % 10 === 0 ? major : minor, [i / 10, lo[1], z], [i / 10, hi[1], z]);
      }
      for (let j = Math.round(lo[1] * 10); j <= Math.round(hi[1] * 10); j++) {
        line(j % 10 === 0 ? major : minor, [lo[0], j / 10, z], [hi[0], j / 10, z]);
      }
      this._grid = [[minor, [0.84, 0.85, 0.87, 1]], [major, [0.66, 0.68, 0.72, 1]]].map(([data, color]) => {
        const buffer = gl.createBuffer();
        gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
        gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(data), gl.STATIC_DRAW);
        return { buffer, count: data.length / FLOATS_PER_VERTEX, color };
      });
    }
    gl.uniform1f(u.uFlat, 1);
    gl.uniform1f(u.uHighlight, 0);
    gl.uniformMatrix4fv(u.uModel, false, poseMatrix(null));
    for (const grid of this._grid) {
      gl.uniform4fv(u.uColor, grid.color);
      this._bindVertices(grid.buffer);
      gl.drawArrays(gl.LINES, 0, grid.count);
    }
    gl.uniform1f(u.uFlat, 0);
  }

  _deleteGrid() {
    if (this._grid && this.gl) for (const grid of this._grid) this.gl.deleteBuffer(grid.buffer);
    this._grid = null;
  }

  // World bounds of all objects at their current poses (null when the scene is empty).
  _sceneBox() {
    let box = null;
    for (const obj of this.objects) {
      if (!obj.box) continue;
      for (const corner of boxCorners(obj.box)) box = growPoint(box, transformPoint(obj.model, corner));
    }
    return box;
  }

  // -------------------------------------------------------------- picking

  // Colour-id picking: draws each object in a unique flat colour into an offscreen
  // target and reads the pixel under the cursor (exact, whatever the shape).
  _pick(clientX, clientY) {
    const gl = this.gl;
    if (!this._pickTarget) {
      const texture = gl.createTexture();
      gl.bindTexture(gl.TEXTURE_2D, texture);
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, this.canvas.width, this.canvas.height, 0, gl.RGBA, gl.UNSIGNED_BYTE, null);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
      const depth = gl.createRenderbuffer();
      gl.bindRenderbuffer(gl.RENDERBUFFER, depth);
      gl.renderbufferStorage(gl.RENDERBUFFER, gl.DEPTH_COMPONENT16, this.canvas.width, this.canvas.height);
      const framebuffer = gl.createFramebuffer();
      gl.bindFramebuffer(gl.FRAMEBUFFER, framebuffer);
      gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, texture, 0);
      gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.RENDERBUFFER, depth);
      this._pickTarget = { framebuffer, texture, depth };
    }
    gl.bindFramebuffer(gl.FRAMEBUFFER, this._pickTarget.framebuffer);
    this._draw(true);
    const rect = this.canvas.getBoundingClientRect();
    const clamp = (v, n) => Math.min(n - 1, Math.max(0, Math.floor(v * n)));
    const x = clamp((clientX - rect.left) / Math.max(1, rect.width), this.canvas.width);
    const y = this.canvas.height - 1 - clamp((clientY - rect.top) / Math.max(1, rect.height), this.canvas.height);
    const pixel = new Uint8Array(4);
    gl.readPixels(x, y, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    this.requestRender(); // the on-screen frame was not touched, but keep it current
    const index = pixel[0] + (pixel[1] << 8) + (pixel[2] << 16) - 1;
    return index >= 0 && index < this.objects.length ? this.objects[index] : null;
  }

  _deletePickTarget() {
    const target = this._pickTarget, gl = this.gl;
    if (target && gl) {
      gl.deleteFramebuffer(target.framebuffer);
      gl.deleteTexture(target.texture);
      gl.deleteRenderbuffer(target.depth);
    }
    this._pickTarget = null;
  }

  // -------------------------------------------------------------- input

  _bindInput() {
    const canvas = this.canvas;
    let drag = null;
    canvas.addEventListener("contextmenu", (event) => event.preventDefault()); // right-drag pans
    canvas.addEventListener("pointerdown", (event) => {
      drag = { x: event.clientX, y: event.clientY, startX: event.clientX, startY: event.clientY,
        pan: event.shiftKey || event.button === 1 || event.button === 2 };
      if (canvas.setPointerCapture) canvas.setPointerCapture(event.pointerId);
    });
    canvas.addEventListener("pointermove", (event) => {
      if (!drag || !this.available) return;
      const dx = event.clientX - drag.x, dy = event.clientY - drag.y;
      drag.x = event.clientX; drag.y = event.clientY;
      const cam = this._camera;
      if (drag.pan || event.shiftKey) {
        // move the target in the view plane so the scene follows the cursor
        const eye = this._eye();
        const forward = normalize(sub(cam.target, eye));
        const right = normalize(cross(forward, [0, 0, 1]));
        const up = cross(right, forward);
        const scale = (2 * cam.distance * Math.tan(FOV / 2)) / Math.max(1, canvas.clientHeight || canvas.height);
        cam.target = [0, 1, 2].map((k) => cam.target[k] - right[k] * dx * scale + up[k] * dy * scale);
      } else {
        cam.yaw -= dx * 0.008;
        cam.pitch = Math.max(-1.55, Math.min(1.55, cam.pitch + dy * 0.008)); // never over the pole
      }
      this.requestRender();
    });
    canvas.addEventListener("pointerup", (event) => {
      if (!drag) return;
      const moved = Math.hypot(event.clientX - drag.startX, event.clientY - drag.startY);
      drag = null;
      if (moved < 4 && this._pickCallback && this.available && event.button === 0) {
        const obj = this._pick(event.clientX, event.clientY);
        this._pickCallback(obj ? obj.id : null, obj ? obj.group : null);
      }
    });
    canvas.addEventListener("pointercancel", () => { drag = null; });
    canvas.addEventListener("wheel", (event) => {
      event.preventDefault(); // zoom the view, not scroll the page
      const factor = Math.exp(Math.max(-1, Math.min(1, event.deltaY * (event.deltaMode === 1 ? 0.05 : 0.0015))));
      this._camera.distance = Math.max(0.02, Math.min(1000, this._camera.distance * factor));
      this.requestRender();
    }, { passive: false });
    canvas.addEventListener("dblclick", () => this.frameAll());
  }
}

// ------------------------------------------------------------------ bounds helpers

function growPoint(box, p) {
  if (!box) return { min: [...p], max: [...p] };
  for (let k = 0; k < 3; k++) { box.min[k] = Math.min(box.min[k], p[k]); box.max[k] = Math.max(box.max[k], p[k]); }
  return box;
}

// Grows an object-frame box by a part's triangles (in the part frame `local`).
function growBox(box, data, local) {
  let partBox = null;
  for (let i = 0; i < data.length; i += FLOATS_PER_VERTEX) partBox = growPoint(partBox, [data[i], data[i + 1], data[i + 2]]);
  for (const corner of boxCorners(partBox)) box = growPoint(box, transformPoint(local, corner));
  return box;
}

function boxCorners(box) {
  const out = [];
  for (let i = 0; i < 8; i++) out.push([(i & 1 ? box.max : box.min)[0], (i & 2 ? box.max : box.min)[1], (i & 4 ? box.max : box.min)[2]]);
  return out;
}

function boxCentre(box) {
  return box ? [0, 1, 2].map((k) => (box.min[k] + box.max[k]) / 2) : [0, 0, 0];
}
