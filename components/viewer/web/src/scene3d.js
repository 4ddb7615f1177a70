// The 3D view: the arm's capsules and S-E-W triangle, the map's voxels, the scene's obstacles,
// witness lines coloured against d_safe / d_lim, and the tip's and the reference's paths.
// Frame: the robot's base frame B, z up, metres.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

export const BACKGROUND = 0x1b1f24;
const ARM_COLOR = 0x9fb7d0;
const PLANE_COLOR = 0x6fa8dc;
const VOXEL_COLOR = 0x8bc34a;
const OBSTACLE_COLOR = 0xd08770;
const PATH_POINTS = 20000;

export function distanceColor(d, dSafe, dLim) {
  if (d <= dLim) return new THREE.Color(0xff4d4d);
  if (d <= dSafe) return new THREE.Color(0xffb000);
  return new THREE.Color(0x4caf50);
}

// A line of up to PATH_POINTS points, appended one at a time.
class Path {
  constructor(color, scene) {
    this.positions = new Float32Array(PATH_POINTS * 3);
    this.count = 0;
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(this.positions, 3));
    g.setDrawRange(0, 0);
    this.line = new THREE.Line(g, new THREE.LineBasicMaterial({ color }));
    this.line.frustumCulled = false;
    scene.add(this.line);
  }
  clear() { this.count = 0; this.line.geometry.setDrawRange(0, 0); }
  push(p) {
    if (!p || p[0] === null) return;
    if (this.count === PATH_POINTS) {  // keep the newer half
      this.positions.copyWithin(0, (PATH_POINTS / 2) * 3);
      this.count = PATH_POINTS / 2;
    }
    this.positions.set(p, this.count * 3);
    this.count++;
    this.line.geometry.attributes.position.needsUpdate = true;
    this.line.geometry.setDrawRange(0, this.count);
  }
}

// Occupied voxels as one instanced mesh; keys "x,y,z" map to instance slots.
class Voxels {
  constructor(scene) {
    this.scene = scene;
    this.slots = new Map();
    this.keys = [];
    this.capacity = 0;
    this.mesh = null;
    this.resolution = 0;
    this.visible = true;
  }
  grow(n) {
    if (n <= this.capacity && this.mesh) return;
    const capacity = Math.max(1024, 2 ** Math.ceil(Math.log2(n)));
    const mesh = new THREE.InstancedMesh(new THREE.BoxGeometry(1, 1, 1),
      new THREE.MeshLambertMaterial({ color: VOXEL_COLOR }), capacity);
    if (this.mesh) {
      for (let i = 0; i < this.keys.length; i++) {
        const m = new THREE.Matrix4();
        this.mesh.getMatrixAt(i, m);
        mesh.setMatrixAt(i, m);
      }
      this.scene.remove(this.mesh);
      this.mesh.dispose();
    }
    mesh.count = this.keys.length;
    mesh.visible = this.visible;
    this.mesh = mesh;
    this.capacity = capacity;
    this.scene.add(mesh);
  }
  apply(msg) {
    if (msg.full) { this.slots.clear(); this.keys = []; }
    this.resolution = msg.resolution || this.resolution;
    const r = this.resolution;
    const add = msg.add || [], remove = msg.remove || [];
    this.grow(this.keys.length + add.length / 3);
    const m = new THREE.Matrix4();
    for (let i = 0; i < remove.length; i += 3) {
      const key = `${remove[i]},${remove[i + 1]},${remove[i + 2]}`;
      const slot = this.slots.get(key);
      if (slot === undefined) continue;
      const last = this.keys.length - 1;
      if (slot !== last) {
        this.mesh.getMatrixAt(last, m);
        this.mesh.setMatrixAt(slot, m);
        this.keys[slot] = this.keys[last];
        this.slots.set(this.keys[slot], slot);
      }
      this.keys.pop();
      this.slots.delete(key);
    }
    for (let i = 0; i < add.length; i += 3) {
      const key = `${add[i]},${add[i + 1]},${add[i + 2]}`;
      if (this.slots.has(key)) continue;
      m.makeScale(r, r, r).setPosition((add[i] + 0.5) * r, (add[i + 1] + 0.5) * r, (add[i + 2] + 0.5) * r);
      this.mesh.setMatrixAt(this.keys.length, m);
      this.slots.set(key, this.keys.length);
      this.keys.push(key);
    }
    this.mesh.count = this.keys.length;
    this.mesh.instanceMatrix.needsUpdate = true;
  }
  setVisible(v) { this.visible = v; if (this.mesh) this.mesh.visible = v; }
  get count() { return this.keys.length; }
}

export class View {
  constructor(container) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    this.renderer.setClearColor(BACKGROUND);
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 50);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(0.8, -0.75, 0.2);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0.0, 0.05, -0.36);
    this.controls.update();
    this.scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(1, -1, 2);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(1.2, 12, 0x3a424c, 0x2a3038);
    grid.rotation.x = Math.PI / 2;  // the grid in B's x-y plane
    this.scene.add(grid);
    this.scene.add(new THREE.AxesHelper(0.15));

    this.armGroup = new THREE.Group();
    this.scene.add(this.armGroup);
    this.armMaterial = new THREE.MeshLambertMaterial({ color: ARM_COLOR });
    this.capsules = [];
    const planeGeometry = new THREE.BufferGeometry();
    planeGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(9), 3));
    this.sew = new THREE.Mesh(planeGeometry, new THREE.MeshBasicMaterial({
      color: PLANE_COLOR, transparent: true, opacity: 0.35, side: THREE.DoubleSide, depthWrite: false }));
    this.sew.frustumCulled = false;
    this.scene.add(this.sew);

    this.obstacles = new THREE.Group();
    this.scene.add(this.obstacles);
    this.voxels = new Voxels(this.scene);
    this.witnessGeometry = new THREE.BufferGeometry();
    this.witnessGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(8 * 6), 3));
    this.witnessGeometry.setAttribute('color', new THREE.BufferAttribute(new Float32Array(8 * 6), 3));
    this.witnesses = new THREE.LineSegments(this.witnessGeometry, new THREE.LineBasicMaterial({ vertexColors: true }));
    this.witnesses.frustumCulled = false;
    this.scene.add(this.witnesses);
    this.tipPath = new Path(0x4fc3f7, this.scene);
    this.refPath = new Path(0xffa94d, this.scene);
    this.dSafe = 0.05;
    this.dLim = 0.01;

    window.addEventListener('resize', () => this.resize());
    this.resize();
  }

  resize() {
    const w = window.innerWidth, h = window.innerHeight;
    this.renderer.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  setObstacles(list) {
    this.obstacles.clear();
    const material = new THREE.MeshLambertMaterial({ color: OBSTACLE_COLOR, transparent: true, opacity: 0.45 });
    for (const o of list) {
      let g;
      if (o.shape === 'box') g = new THREE.BoxGeometry(o.size[0], o.size[1], o.size[2]);
      else if (o.shape === 'sphere') g = new THREE.SphereGeometry(o.radius, 24, 16);
      else if (o.shape === 'capsule') g = new THREE.CapsuleGeometry(o.radius, o.length, 8, 16).rotateX(Math.PI / 2);
      else if (o.shape === 'cylinder') g = new THREE.CylinderGeometry(o.radius, o.radius, o.length, 24).rotateX(Math.PI / 2);
      else if (o.shape === 'plane') g = new THREE.PlaneGeometry(2, 2);
      else continue;
      const mesh = new THREE.Mesh(g, material);
      mesh.position.set(o.p[0], o.p[1], o.p[2]);
      mesh.quaternion.set(o.q[1], o.q[2], o.q[3], o.q[0]);
      mesh.name = o.name;
      this.obstacles.add(mesh);
    }
  }

  // movers: [{name, present, p, q}]: the scene's moving obstacles at the frame's time.
  moveObstacles(movers) {
    if (!movers) return;
    for (const m of movers) {
      const mesh = this.obstacles.getObjectByName(m.name);
      if (!mesh) continue;
      mesh.visible = m.present;
      mesh.position.set(m.p[0], m.p[1], m.p[2]);
      mesh.quaternion.set(m.q[1], m.q[2], m.q[3], m.q[0]);
    }
  }

  // caps: [[ax,ay,az,bx,by,bz,r], ...]: a cylinder and two spheres each.
  setArm(arm) {
    if (!arm) return;
    while (this.capsules.length < arm.caps.length) {
      const c = {
        body: new THREE.Mesh(new THREE.CylinderGeometry(1, 1, 1, 20), this.armMaterial),
        a: new THREE.Mesh(new THREE.SphereGeometry(1, 20, 12), this.armMaterial),
        b: new THREE.Mesh(new THREE.SphereGeometry(1, 20, 12), this.armMaterial),
      };
      this.armGroup.add(c.body, c.a, c.b);
      this.capsules.push(c);
    }
    const up = new THREE.Vector3(0, 1, 0);
    arm.caps.forEach((cap, i) => {
      const a = new THREE.Vector3(cap[0], cap[1], cap[2]);
      const b = new THREE.Vector3(cap[3], cap[4], cap[5]);
      const r = cap[6];
      const c = this.capsules[i];
      const axis = b.clone().sub(a);
      const length = Math.max(axis.length(), 1e-6);
      c.body.position.copy(a).add(b).multiplyScalar(0.5);
      c.body.quaternion.setFromUnitVectors(up, axis.normalize());
      c.body.scale.set(r, length, r);
      c.a.position.copy(a); c.a.scale.setScalar(r);
      c.b.position.copy(b); c.b.scale.setScalar(r);
    });
    this.sew.visible = !!arm.sew;
    if (arm.sew) {
      const p = this.sew.geometry.attributes.position;
      arm.sew.forEach((v, i) => p.setXYZ(i, v[0], v[1], v[2]));
      p.needsUpdate = true;
      this.sew.geometry.computeVertexNormals();
    }
  }

  // wit: [[ax,ay,az,ox,oy,oz,d,part,id], ...]
  setWitnesses(wit) {
    const pos = this.witnessGeometry.attributes.position, col = this.witnessGeometry.attributes.color;
    const n = Math.min((wit || []).length, 8);
    for (let i = 0; i < n; i++) {
      const w = wit[i];
      const c = distanceColor(w[6], this.dSafe, this.dLim);
      pos.setXYZ(2 * i, w[0], w[1], w[2]);
      pos.setXYZ(2 * i + 1, w[3], w[4], w[5]);
      col.setXYZ(2 * i, c.r, c.g, c.b);
      col.setXYZ(2 * i + 1, c.r, c.g, c.b);
    }
    pos.needsUpdate = true;
    col.needsUpdate = true;
    this.witnessGeometry.setDrawRange(0, 2 * n);
  }

  render() {
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
  }
}
