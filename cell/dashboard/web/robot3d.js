// 3D view of a robot drawn from its OPW model with three.js: links between the joint points,
// the TCP trace, $WORLD, $BASE and $TOOL frames and the calibrated bases. Units: the scene is in
// metres, Z up; the cell's data is in millimetres and degrees.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { frameMatrix, multiply, opwChain, translation } from './kin.js';

const TRACE_POINTS = 3000;
const MM = 0.001;

function toMatrix4(m) {
  const r = new THREE.Matrix4();
  r.set(m[0], m[1], m[2], m[3] * MM, m[4], m[5], m[6], m[7] * MM, m[8], m[9], m[10], m[11] * MM, 0, 0, 0, 1);
  return r;
}

function triad(size) {
  const g = new THREE.AxesHelper(size);
  g.matrixAutoUpdate = false;
  return g;
}

export class RobotView3D {
  /** Throws if WebGL is not available. */
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.kind = 'webgl';
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xf4f6f8);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 50);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(2.4, -2.4, 1.8);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0.4, 0, 0.6);
    this.controls.addEventListener('change', () => (this.dirty = true));
    this.controls.update();
    this.scene.add(new THREE.AmbientLight(0xffffff, 0.6));
    const sun = new THREE.DirectionalLight(0xffffff, 0.9);
    sun.position.set(2, -3, 4);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(4, 20, 0x999999, 0xdddddd);
    grid.rotation.x = Math.PI / 2;
    this.scene.add(grid);
    this.world = triad(0.3);
    this.scene.add(this.world);
    this.baseFrame = triad(0.2);
    this.toolFrame = triad(0.12);
    this.scene.add(this.baseFrame, this.toolFrame);
    this.calibrated = new THREE.Group();
    this.scene.add(this.calibrated);
    const linkMat = new THREE.MeshStandardMaterial({ color: 0xf28c28, metalness: 0.1, roughness: 0.6 });
    const jointMat = new THREE.MeshStandardMaterial({ color: 0x333333 });
    this.links = [];
    this.joints = [];
    for (let i = 0; i < 5; i++) {
      const link = new THREE.Mesh(new THREE.CylinderGeometry(1, 1, 1, 16), linkMat);
      this.links.push(link);
      this.scene.add(link);
    }
    for (let i = 0; i < 6; i++) {
      const joint = new THREE.Mesh(new THREE.SphereGeometry(0.05, 16, 12), jointMat);
      this.joints.push(joint);
      this.scene.add(joint);
    }
    const pedestal = new THREE.Mesh(new THREE.CylinderGeometry(0.18, 0.22, 0.05, 24), jointMat);
    pedestal.rotation.x = Math.PI / 2;
    pedestal.position.z = 0.025;
    this.scene.add(pedestal);
    this.tracePositions = new Float32Array(TRACE_POINTS * 3);
    const traceGeo = new THREE.BufferGeometry();
    traceGeo.setAttribute('position', new THREE.BufferAttribute(this.tracePositions, 3));
    traceGeo.setDrawRange(0, 0);
    this.trace = new THREE.Line(traceGeo, new THREE.LineBasicMaterial({ color: 0x1f6feb }));
    this.trace.frustumCulled = false;
    this.scene.add(this.trace);
    this.traceCount = 0;
    this.opw = null;
    this.dirty = true;
    this.resize();
    new ResizeObserver(() => this.resize()).observe(container);
    const loop = () => {
      if (this.dirty) {
        this.dirty = false;
        this.renderer.render(this.scene, this.camera);
      }
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  resize() {
    const w = this.container.clientWidth || 400, h = this.container.clientHeight || 300;
    this.renderer.setSize(w, h, false);
    this.renderer.domElement.style.width = '100%';
    this.renderer.domElement.style.height = '100%';
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.dirty = true;
  }

  setModel(opw) {
    this.opw = opw;
    const r = Math.max(0.03, (Math.abs(opw.c2) + Math.abs(opw.c3)) * MM * 0.04);
    this.links.forEach((l, i) => l.scale.set(r * (1 - i * 0.12), 1, r * (1 - i * 0.12)));
    this.dirty = true;
  }

  /** axes: A1..A6 deg; tool/base: KRL frames; tcp: [x,y,z] mm in $WORLD for the trace. */
  setPose(axes, tool, base, tcp) {
    if (!this.opw) return;
    const { points, flange } = opwChain(this.opw, axes);
    const up = new THREE.Vector3(0, 1, 0);
    for (let i = 0; i < 5; i++) {
      const a = new THREE.Vector3(...points[i]).multiplyScalar(MM);
      const b = new THREE.Vector3(...points[i + 1]).multiplyScalar(MM);
      const d = b.clone().sub(a);
      const len = d.length();
      const link = this.links[i];
      link.visible = len > 1e-6;
      if (!link.visible) continue;
      link.position.copy(a).add(b).multiplyScalar(0.5);
      link.quaternion.setFromUnitVectors(up, d.normalize());
      link.scale.y = len;
    }
    points.forEach((p, i) => this.joints[i].position.set(p[0] * MM, p[1] * MM, p[2] * MM));
    const tcpM = multiply(flange, frameMatrix(tool));
    this.toolFrame.matrix.copy(toMatrix4(tcpM));
    this.baseFrame.matrix.copy(toMatrix4(frameMatrix(base)));
    const p = tcp || translation(tcpM);
    this.addTrace(p);
    this.dirty = true;
  }

  addTrace(p) {
    const n = this.traceCount;
    const last = n > 0 ? this.tracePositions.subarray((n - 1) * 3, n * 3) : null;
    const x = p[0] * MM, y = p[1] * MM, z = p[2] * MM;
    if (last && Math.abs(last[0] - x) + Math.abs(last[1] - y) + Math.abs(last[2] - z) < 5e-4) return;
    if (n === TRACE_POINTS) {
      this.tracePositions.copyWithin(0, 3);
      this.tracePositions.set([x, y, z], (n - 1) * 3);
    } else {
      this.tracePositions.set([x, y, z], n * 3);
      this.traceCount++;
    }
    this.trace.geometry.setDrawRange(0, this.traceCount);
    this.trace.geometry.attributes.position.needsUpdate = true;
  }

  clearTrace() {
    this.traceCount = 0;
    this.trace.geometry.setDrawRange(0, 0);
    this.dirty = true;
  }

  /** bases: [{base_number, base_in_world}] */
  setCalibratedBases(bases) {
    this.calibrated.clear();
    for (const b of bases) {
      const t = triad(0.15);
      t.matrix.copy(toMatrix4(frameMatrix(b.base_in_world)));
      this.calibrated.add(t);
    }
    this.dirty = true;
  }
}
