// The orchard hand viewer (crate orchard-viewer). Reads the scene JSON of the page (SI units,
// hand frame H; hand primitives in their link frames) and draws it with three.js.
//
// Forward kinematics is computed here, in double precision, from the exported kinematic tree:
// hand_from_child = hand_from_parent * origin * motion(q) (paper eqs. (1)-(3)), with the joint
// positions from the actuator sliders through the coupling q = ratio * u + offset. On load the
// page recomputes the scene's fk_check samples (link poses of the Rust FK) and publishes the
// largest difference in window.orchardViewer; above 1e-9 it logs a console error.
//
// window.orchardViewer: { ready, frames, fkMaxError (m), fkMaxQuaternionError, fkSamples,
// setActuators(u), linkPoses(), counts } for tests and scripting.

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const status = {
  ready: false,
  frames: 0,
  fkMaxError: null,
  fkMaxQuaternionError: null,
  fkSamples: 0,
  counts: {},
};
window.orchardViewer = status;

const data = JSON.parse(document.getElementById('orchard-scene').textContent);

// ---------------------------------------------------------------- poses, double precision
// A pose is { t: [x, y, z], q: [w, x, y, z] } (parent_from_child).
const IDENTITY = { t: [0, 0, 0], q: [1, 0, 0, 0] };

function qmul(a, b) {
  const [aw, ax, ay, az] = a;
  const [bw, bx, by, bz] = b;
  return [
    aw * bw - ax * bx - ay * by - az * bz,
    aw * bx + ax * bw + ay * bz - az * by,
    aw * by - ax * bz + ay * bw + az * bx,
    aw * bz + ax * by - ay * bx + az * bw,
  ];
}

// Rotates v by the unit quaternion q.
function qrot(q, v) {
  const [w, x, y, z] = q;
  const tx = 2 * (y * v[2] - z * v[1]);
  const ty = 2 * (z * v[0] - x * v[2]);
  const tz = 2 * (x * v[1] - y * v[0]);
  return [
    v[0] + w * tx + (y * tz - z * ty),
    v[1] + w * ty + (z * tx - x * tz),
    v[2] + w * tz + (x * ty - y * tx),
  ];
}

function compose(a, b) {
  const r = qrot(a.q, b.t);
  return { t: [a.t[0] + r[0], a.t[1] + r[1], a.t[2] + r[2]], q: qmul(a.q, b.q) };
}

function poseOf(p) {
  return { t: p.translation.slice(), q: p.rotation_wxyz.slice() };
}

// The motion of a joint at position x: rotation about, or translation along, its axis.
function motion(joint, x) {
  const a = joint.axis;
  if (joint.kind === 'revolute' || joint.kind === 'continuous') {
    const s = Math.sin(0.5 * x);
    return { t: [0, 0, 0], q: [Math.cos(0.5 * x), a[0] * s, a[1] * s, a[2] * s] };
  }
  if (joint.kind === 'prismatic') {
    return { t: [a[0] * x, a[1] * x, a[2] * x], q: [1, 0, 0, 0] };
  }
  return IDENTITY;
}

const origins = data.joints.map((j) => poseOf(j.origin));

// hand_from_link for joint positions q (DOF order); links[0] is the root H.
function forwardKinematics(q) {
  const poses = new Array(data.links.length).fill(IDENTITY);
  data.joints.forEach((j, i) => {
    const m = j.dof === null ? IDENTITY : motion(j, q[j.dof]);
    poses[j.child] = compose(compose(poses[j.parent], origins[i]), m);
  });
  return poses;
}

function jointsFromActuators(u) {
  const q = new Array(data.dofs.length).fill(0);
  for (const d of data.coupling) q[d.dof] = d.ratio * u[d.actuator] + d.offset;
  return q;
}

function fkCheck() {
  let dt = 0;
  let dq = 0;
  for (const sample of data.fk_check) {
    const poses = forwardKinematics(jointsFromActuators(sample.actuators));
    sample.hand_from_link.forEach((ref, i) => {
      const p = poses[i];
      for (let k = 0; k < 3; k++) dt = Math.max(dt, Math.abs(p.t[k] - ref.translation[k]));
      let dot = 0;
      for (let k = 0; k < 4; k++) dot += p.q[k] * ref.rotation_wxyz[k];
      const sign = dot < 0 ? -1 : 1;
      for (let k = 0; k < 4; k++) dq = Math.max(dq, Math.abs(p.q[k] - sign * ref.rotation_wxyz[k]));
    });
  }
  status.fkMaxError = dt;
  status.fkMaxQuaternionError = dq;
  status.fkSamples = data.fk_check.length;
  if (!(dt <= 1e-9 && dq <= 1e-9)) {
    console.error(`orchard viewer: the JavaScript FK differs from the Rust FK by ${dt} m, ${dq} (quaternion)`);
  }
}

// ---------------------------------------------------------------- three.js scene
const COLOURS = {
  hand: 0x5b84c4,
  palm: 0x4a6fa8,
  pad: 0x2fb3a3,
  object: 0xf28c28,
  arrow: 0xe0201c,
  contact: 0xffd21f,
  cone: 0x2ea043,
  background: 0xf7f7f5,
};

const container = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
renderer.setSize(container.clientWidth, container.clientHeight);
renderer.setClearColor(COLOURS.background);
container.appendChild(renderer.domElement);

const world = new THREE.Scene();
const camera = new THREE.PerspectiveCamera(35, container.clientWidth / container.clientHeight, 0.001, 20);
world.add(new THREE.HemisphereLight(0xffffff, 0x9a9a9a, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 2.0);
sun.position.set(0.4, 0.8, 1.0);
world.add(sun);

const vec = (a) => new THREE.Vector3(a[0], a[1], a[2]);
const UP = new THREE.Vector3(0, 1, 0);

function place(obj, pose) {
  obj.position.set(pose.translation[0], pose.translation[1], pose.translation[2]);
  const [w, x, y, z] = pose.rotation_wxyz;
  obj.quaternion.set(x, y, z, w);
}

function lit(colour, extra = {}) {
  return new THREE.MeshLambertMaterial({ color: colour, ...extra });
}

// A mesh (or group) of a scene shape, in the shape's frame.
function shapeObject(shape, material) {
  switch (shape.type) {
    case 'capsule': {
      const a = vec(shape.a);
      const b = vec(shape.b);
      const axis = new THREE.Vector3().subVectors(b, a);
      const length = axis.length();
      const geometry = length > 1e-12
        ? new THREE.CapsuleGeometry(shape.radius, length, 8, 20)
        : new THREE.SphereGeometry(shape.radius, 20, 14);
      const mesh = new THREE.Mesh(geometry, material);
      mesh.position.copy(a).addScaledVector(axis, 0.5);
      if (length > 1e-12) mesh.quaternion.setFromUnitVectors(UP, axis.normalize());
      return mesh;
    }
    case 'sphere': {
      const mesh = new THREE.Mesh(new THREE.SphereGeometry(shape.radius, 32, 20), material);
      mesh.position.copy(vec(shape.center));
      return mesh;
    }
    case 'box': {
      const h = shape.half_extents;
      const mesh = new THREE.Mesh(new THREE.BoxGeometry(2 * h[0], 2 * h[1], 2 * h[2]), material);
      place(mesh, shape.pose);
      return mesh;
    }
    case 'cylinder': {
      const geometry = new THREE.CylinderGeometry(shape.radius, shape.radius, 2 * shape.half_length, 32);
      geometry.rotateX(Math.PI / 2); // three's cylinders run along y, ours along z
      const mesh = new THREE.Mesh(geometry, material);
      place(mesh, shape.pose);
      return mesh;
    }
    case 'ellipsoid': {
      const mesh = new THREE.Mesh(new THREE.SphereGeometry(1, 40, 24), material);
      place(mesh, shape.pose);
      mesh.scale.set(shape.semi_axes[0], shape.semi_axes[1], shape.semi_axes[2]);
      return mesh;
    }
    case 'mesh': {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.Float32BufferAttribute(shape.vertices.flat(), 3));
      geometry.setIndex(shape.triangles.flat());
      const flat = geometry.toNonIndexed();
      flat.computeVertexNormals();
      return new THREE.Mesh(flat, material);
    }
    case 'compound': {
      const group = new THREE.Group();
      for (const part of shape.parts) group.add(shapeObject(part, material));
      return group;
    }
    default:
      throw new Error(`orchard viewer: unknown shape type ${shape.type}`);
  }
}

// The hand: one group per link, placed by forwardKinematics.
const linkGroups = data.links.map((link) => {
  const g = new THREE.Group();
  g.name = link.name;
  world.add(g);
  return g;
});
const materials = { hand: lit(COLOURS.hand), palm: lit(COLOURS.palm), pad: lit(COLOURS.pad) };
for (const s of data.shapes) {
  const material = s.segment === 'fingertip' ? materials.pad : s.finger === null ? materials.palm : materials.hand;
  const obj = shapeObject(s.shape, material);
  obj.name = s.name;
  linkGroups[s.link].add(obj);
}

const layers = { object: new THREE.Group(), contacts: new THREE.Group(), arrows: new THREE.Group(), cones: new THREE.Group(), workspace: new THREE.Group() };
for (const g of Object.values(layers)) world.add(g);

if (data.object) {
  const o = shapeObject(data.object.shape, lit(COLOURS.object, { transparent: true, opacity: 0.55, depthWrite: false }));
  const holder = new THREE.Group();
  holder.name = data.object.name;
  place(holder, data.object.hand_from_object);
  holder.add(o);
  layers.object.add(holder);
}

// Contact points and force arrows are drawn unlit and on top of everything (no depth test), so
// that they stay visible inside the object and behind the fingers; "transparent" (at opacity 1)
// puts them in the pass after the translucent object, in their render order.
const contactMaterial = new THREE.MeshBasicMaterial({ color: COLOURS.contact, depthTest: false, transparent: true });
const arrowMaterial = new THREE.MeshBasicMaterial({ color: COLOURS.arrow, depthTest: false, transparent: true });
const coneMaterial = new THREE.MeshLambertMaterial({ color: COLOURS.cone, transparent: true, opacity: 0.4, side: THREE.DoubleSide, depthWrite: false });
const display = data.display;
let arrows = 0;
let cones = 0;
for (const c of data.contacts) {
  const p = vec(c.position_h);
  const n = vec(c.normal_h).normalize();
  const dot = new THREE.Mesh(new THREE.SphereGeometry(display.contact_radius_m, 12, 8), contactMaterial);
  dot.position.copy(p);
  dot.renderOrder = 11;
  layers.contacts.add(dot);
  if (c.force_h && display.force_scale_m_per_n > 0) {
    // The force on the object, drawn from the contact point into the (translucent) object.
    const f = vec(c.force_h);
    const length = f.length() * display.force_scale_m_per_n;
    if (length > 1e-6) {
      const dir = f.clone().normalize();
      const head = Math.min(0.35 * length, 0.007);
      const arrow = new THREE.Group();
      const shaft = new THREE.Mesh(new THREE.CylinderGeometry(0.0008, 0.0008, length - head, 12), arrowMaterial);
      shaft.position.y = 0.5 * (length - head);
      const tip = new THREE.Mesh(new THREE.ConeGeometry(0.0022, head, 16), arrowMaterial);
      tip.position.y = length - 0.5 * head;
      shaft.renderOrder = 10;
      tip.renderOrder = 10;
      arrow.add(shaft, tip);
      arrow.position.copy(p);
      arrow.quaternion.setFromUnitVectors(UP, dir);
      layers.arrows.add(arrow);
      arrows++;
    }
  }
  if (c.mu !== null && c.mu > 0) {
    // Apex at the contact, opening into the object (axis n), half-angle atan(mu).
    const h = display.cone_height_m;
    const geometry = new THREE.ConeGeometry(h * c.mu, h, 32, 1, true);
    geometry.rotateX(Math.PI); // apex to -y ...
    geometry.translate(0, 0.5 * h, 0); // ... at the origin, base at +h
    const cone = new THREE.Mesh(geometry, coneMaterial);
    cone.position.copy(p);
    cone.quaternion.setFromUnitVectors(UP, n);
    layers.cones.add(cone);
    cones++;
  }
}
for (const cloud of data.workspaces) {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.Float32BufferAttribute(cloud.points_h.flat(), 3));
  const [r, g, b] = cloud.colour;
  const material = new THREE.PointsMaterial({ color: new THREE.Color(`rgb(${r},${g},${b})`), size: 2, sizeAttenuation: false });
  const points = new THREE.Points(geometry, material);
  points.name = cloud.finger;
  layers.workspace.add(points);
}
status.counts = { links: data.links.length, shapes: data.shapes.length, contacts: data.contacts.length, arrows, cones, clouds: data.workspaces.length };

// ---------------------------------------------------------------- configuration
let lastPoses = [];
function showJoints(q) {
  lastPoses = forwardKinematics(q);
  lastPoses.forEach((p, i) => {
    linkGroups[i].position.set(p.t[0], p.t[1], p.t[2]);
    linkGroups[i].quaternion.set(p.q[1], p.q[2], p.q[3], p.q[0]);
  });
  requestRender();
}

const u = data.initial_actuators.slice();
const sliders = [];
const sliderBox = document.getElementById('sliders');
data.actuators.forEach((a, i) => {
  const row = document.createElement('div');
  row.className = 'slider';
  const label = document.createElement('label');
  const name = document.createElement('span');
  name.textContent = a.name;
  name.title = `drives ${a.joints.join(', ')}`;
  const value = document.createElement('span');
  label.append(name, value);
  const input = document.createElement('input');
  input.type = 'range';
  input.min = String(a.range[0]);
  input.max = String(a.range[1]);
  input.step = 'any';
  input.value = String(u[i]);
  input.disabled = !(a.range[1] > a.range[0]);
  input.setAttribute('aria-label', a.name);
  const shown = () => { value.textContent = `${(Number(input.value) * 180 / Math.PI).toFixed(1)}°`; };
  shown();
  input.addEventListener('input', () => {
    u[i] = Number(input.value);
    shown();
    showJoints(jointsFromActuators(u));
  });
  row.append(label, input);
  sliderBox.append(row);
  sliders.push({ input, shown });
});

function resetConfiguration() {
  data.initial_actuators.forEach((x, i) => { u[i] = x; sliders[i].input.value = String(x); sliders[i].shown(); });
  showJoints(data.initial_joints);
}
document.getElementById('reset').addEventListener('click', resetConfiguration);

// ---------------------------------------------------------------- toggles
const toggleBox = document.getElementById('toggles');
function toggle(label, layer, available, initially) {
  const row = document.createElement('label');
  row.className = 'toggle';
  const box = document.createElement('input');
  box.type = 'checkbox';
  box.checked = available && initially;
  box.disabled = !available;
  layer.visible = box.checked;
  box.addEventListener('change', () => { layer.visible = box.checked; requestRender(); });
  row.append(box, ` ${label}`);
  toggleBox.append(row);
}
toggle('Object', layers.object, !!data.object, true);
toggle('Contact points (yellow)', layers.contacts, data.contacts.length > 0, true);
toggle('Force arrows (red)', layers.arrows, arrows > 0, true);
toggle('Friction cones (green)', layers.cones, cones > 0, true);
toggle('Fingertip workspaces', layers.workspace, data.workspaces.length > 0, true);

// ---------------------------------------------------------------- camera, rendering
const controls = new OrbitControls(camera, renderer.domElement);
let renderPending = false;
function requestRender() {
  if (renderPending) return;
  renderPending = true;
  requestAnimationFrame(() => {
    renderPending = false;
    renderer.render(world, camera);
    status.frames++;
    if (!status.ready) {
      // Set in the frame after the first one, when the first frame has been presented.
      requestAnimationFrame(() => {
        status.ready = true;
        document.documentElement.dataset.orchardReady = '1';
      });
    }
  });
}
controls.addEventListener('change', requestRender);

function frameCamera() {
  // A grasp: the object and its contacts, with room around them; otherwise the whole hand.
  const box = new THREE.Box3();
  if (data.object) {
    box.expandByObject(layers.object);
    box.expandByObject(layers.arrows);
  } else {
    for (const g of linkGroups) box.expandByObject(g);
  }
  const centre = box.getCenter(new THREE.Vector3());
  let size = box.getSize(new THREE.Vector3()).length();
  if (data.object) size = Math.max(3 * size, 0.12);
  const distance = (0.5 * size) / Math.tan((camera.fov * Math.PI) / 360);
  // H: x along the fingers, drawn upwards; seen from the palm side (-y), a little from the side.
  camera.up.set(1, 0, 0);
  camera.position.copy(centre).add(new THREE.Vector3(0.15, -0.75, 0.65).normalize().multiplyScalar(distance));
  camera.near = distance / 100;
  camera.far = distance * 100;
  camera.updateProjectionMatrix();
  controls.target.copy(centre);
  controls.update();
}

window.addEventListener('resize', () => {
  camera.aspect = container.clientWidth / container.clientHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(container.clientWidth, container.clientHeight);
  requestRender();
});

// ---------------------------------------------------------------- start
document.getElementById('title').textContent = data.title;
fkCheck();
showJoints(data.initial_joints);
frameCamera();
document.getElementById('status').textContent =
  `${data.model}: ${data.links.length} links, ${data.shapes.length} primitives, ${data.contacts.length} contacts.\n` +
  `Forward kinematics: in this page (double precision) from the model's joint tree; ` +
  `largest difference to the Rust FK over ${status.fkSamples} configurations: ${status.fkMaxError.toExponential(1)} m.\n` +
  `Units: m in the scene; slider values in degrees.`;

status.setActuators = (values) => {
  values.forEach((x, i) => {
    sliders[i].input.value = String(x);
    sliders[i].input.dispatchEvent(new Event('input'));
  });
};
status.linkPoses = () => linkGroups.map((g) => ({
  t: [g.position.x, g.position.y, g.position.z],
  q: [g.quaternion.w, g.quaternion.x, g.quaternion.y, g.quaternion.z],
}));
requestRender();
