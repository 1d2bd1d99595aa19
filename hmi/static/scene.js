// The 3D view: the arm drawn from the frames the server computes (base, DH frames 1..n, tool),
// Z up as in the robot files. Links are cylinders between consecutive frame origins, joint
// axes short cylinders (boxes for prismatic joints) along each joint's z axis.
import * as THREE from "three";
import { OrbitControls } from "/vendor/OrbitControls.js";

const Y = new THREE.Vector3(0, 1, 0);

function matrixOf(rows) {
  const m = new THREE.Matrix4();
  m.set(...rows[0], ...rows[1], ...rows[2], ...rows[3]);
  return m;
}

function triad(length, radius) {
  const group = new THREE.Group();
  const colours = [0xd0342c, 0x2c9b3a, 0x2a5bd7];
  const dirs = [new THREE.Vector3(1, 0, 0), new THREE.Vector3(0, 1, 0), new THREE.Vector3(0, 0, 1)];
  dirs.forEach((d, i) => {
    const mat = new THREE.MeshBasicMaterial({ color: colours[i] });
    const shaft = new THREE.Mesh(new THREE.CylinderGeometry(radius, radius, length, 8), mat);
    shaft.quaternion.setFromUnitVectors(Y, d);
    shaft.position.copy(d.clone().multiplyScalar(length / 2));
    const head = new THREE.Mesh(new THREE.ConeGeometry(radius * 2.5, length * 0.22, 10), mat);
    head.quaternion.setFromUnitVectors(Y, d);
    head.position.copy(d.clone().multiplyScalar(length));
    group.add(shaft, head);
  });
  group.matrixAutoUpdate = false;
  return group;
}

export class ArmScene {
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xf7f9fb);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 50);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = false;
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8899aa, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(2, -3, 4);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(2, 20, 0x99a4b0, 0xd3d9df);
    grid.rotation.x = Math.PI / 2;
    this.scene.add(grid);
    this.world = triad(0.25, 0.004);
    this.scene.add(this.world);
    this.arm = new THREE.Group();
    this.scene.add(this.arm);
    this.trailPoints = [];
    this.trail = new THREE.Line(new THREE.BufferGeometry(),
      new THREE.LineBasicMaterial({ color: 0xe07b00 }));
    this.scene.add(this.trail);
    this.target = triad(0.09, 0.004);
    this.target.visible = false;
    this.scene.add(this.target);
    this.cloud = null;
    this.show = { frames: true, axes: true, tool: true, trail: true };
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
    const loop = () => { this.renderer.render(this.scene, this.camera); requestAnimationFrame(loop); };
    loop();
  }

  resize() {
    const w = this.container.clientWidth, h = this.container.clientHeight;
    this.renderer.setSize(w, h, false);
    this.renderer.domElement.style.width = w + "px";
    this.renderer.domElement.style.height = h + "px";
    this.camera.aspect = w / Math.max(h, 1);
    this.camera.updateProjectionMatrix();
  }

  // Build the meshes for a robot: config.joints (types) and config.convention.
  build(config) {
    this.arm.clear();
    this.config = config;
    const n = config.nq;
    this.links = [];
    const linkMat = new THREE.MeshStandardMaterial({ color: 0x8a99a8, metalness: 0.2, roughness: 0.5 });
    for (let i = 0; i <= n; i++) {
      const mesh = new THREE.Mesh(new THREE.CylinderGeometry(0.028, 0.028, 1, 20), linkMat);
      this.links.push(mesh);
      this.arm.add(mesh);
    }
    this.joints = config.joints.map((j) => {
      const prismatic = j.type === "prismatic";
      const geom = prismatic ? new THREE.BoxGeometry(0.06, 0.16, 0.06)
        : new THREE.CylinderGeometry(0.045, 0.045, 0.11, 24);
      const mesh = new THREE.Mesh(geom, new THREE.MeshStandardMaterial({
        color: prismatic ? 0x3f8f5a : 0xd9822b, metalness: 0.1, roughness: 0.6 }));
      mesh.matrixAutoUpdate = false;
      this.arm.add(mesh);
      return mesh;
    });
    this.frames = [];
    for (let i = 0; i <= n; i++) {
      const t = triad(0.07, 0.0025);
      this.frames.push(t);
      this.arm.add(t);
    }
    this.tool = triad(0.12, 0.004);
    this.arm.add(this.tool);
    this.clearTrail();
    this.setCloud(null);
    this.applyVisibility();
  }

  // frames: (n + 2) 4x4 row-major: base, DH frames 1..n, tool.
  update(frames) {
    if (!frames || !this.links) return;
    const n = this.config.nq;
    const origins = frames.map((f) => new THREE.Vector3(f[0][3], f[1][3], f[2][3]));
    // link i from the frame it hangs from (a tree's parent; frame i-1 in a chain), and the
    // last one to the tool
    const parents = this.config.parents || [...Array(n).keys()].map((i) => i - 1);
    this.links.forEach((mesh, i) => {
      const a = origins[i < n ? parents[i] + 1 : n], b = origins[i + 1];
      const d = b.clone().sub(a), len = d.length();
      mesh.visible = len > 1e-6;
      if (!mesh.visible) return;
      mesh.position.copy(a.clone().add(b).multiplyScalar(0.5));
      mesh.quaternion.setFromUnitVectors(Y, d.normalize());
      mesh.scale.set(1, len, 1);
    });
    // joint i moves along/about z of frame i-1 (standard DH) or frame i (modified DH)
    const shift = this.config.convention === "modified" ? 1 : 0;
    const rot = new THREE.Matrix4().makeRotationX(Math.PI / 2);  // cylinder's y onto the frame's z
    this.joints.forEach((mesh, i) => {
      mesh.matrix.copy(matrixOf(frames[i + shift])).multiply(rot);
    });
    this.frames.forEach((t, i) => { t.matrix.copy(matrixOf(frames[i])); });
    this.tool.matrix.copy(matrixOf(frames[n + 1]));
    this.lastFrames = frames;
  }

  addTrail(frame) {
    this.trailPoints.push(new THREE.Vector3(frame[0][3], frame[1][3], frame[2][3]));
    this.trail.geometry.dispose();
    this.trail.geometry = new THREE.BufferGeometry().setFromPoints(this.trailPoints);
  }

  clearTrail() {
    this.trailPoints = [];
    this.trail.geometry.dispose();
    this.trail.geometry = new THREE.BufferGeometry();
  }

  showTarget(T, ok) {
    if (!T) { this.target.visible = false; return; }
    this.target.matrix.copy(matrixOf(T));
    this.target.visible = !ok;  // only a target the arm could not reach is drawn apart
  }

  setCloud(points) {
    if (this.cloud) { this.scene.remove(this.cloud); this.cloud.geometry.dispose(); this.cloud = null; }
    if (!points) return;
    const geom = new THREE.BufferGeometry();
    geom.setAttribute("position", new THREE.Float32BufferAttribute(points.flat(), 3));
    this.cloud = new THREE.Points(geom, new THREE.PointsMaterial({
      color: 0x3d7fd1, size: 0.008, transparent: true, opacity: 0.45 }));
    this.scene.add(this.cloud);
  }

  applyVisibility() {
    if (!this.frames) return;
    this.frames.forEach((t) => { t.visible = this.show.frames; });
    this.joints.forEach((m) => { m.visible = this.show.axes; });
    this.tool.visible = this.show.tool;
    this.trail.visible = this.show.trail;
  }

  resetCamera(reach) {
    const r = Math.max(reach, 0.5);
    this.camera.position.set(1.6 * r, -2.0 * r, 1.3 * r);
    this.controls.target.set(0, 0, 0.35 * r);
    this.controls.update();
  }
}
