// Forward kinematics of an OPW robot for drawing (docs/motion.md): joint positions in $ROBROOT,
// millimetres; KRL axis angle A relates to the OPW angle by theta = sign * A + offset (degrees).
// Frames are KRL frames {x, y, z, a, b, c}: R = Rz(A) * Ry(B) * Rx(C), millimetres and degrees.

const DEG = Math.PI / 180;

/** 4x4 matrices are arrays of 16 numbers, row-major. */
export function identity() {
  return [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
}

export function multiply(m, n) {
  const r = new Array(16).fill(0);
  for (let i = 0; i < 4; i++) {
    for (let j = 0; j < 4; j++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += m[i * 4 + k] * n[k * 4 + j];
      r[i * 4 + j] = s;
    }
  }
  return r;
}

function rotZ(t) {
  const c = Math.cos(t), s = Math.sin(t);
  return [c, -s, 0, 0, s, c, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
}
function rotY(t) {
  const c = Math.cos(t), s = Math.sin(t);
  return [c, 0, s, 0, 0, 1, 0, 0, -s, 0, c, 0, 0, 0, 0, 1];
}
function rotX(t) {
  const c = Math.cos(t), s = Math.sin(t);
  return [1, 0, 0, 0, 0, c, -s, 0, 0, s, c, 0, 0, 0, 0, 1];
}

/** Homogeneous matrix of a KRL frame. Missing members count as 0. */
export function frameMatrix(f) {
  const g = f || {};
  const m = multiply(multiply(rotZ((g.a || 0) * DEG), rotY((g.b || 0) * DEG)), rotX((g.c || 0) * DEG));
  m[3] = g.x || 0;
  m[7] = g.y || 0;
  m[11] = g.z || 0;
  return m;
}

/** KRL frame {x,y,z,a,b,c} of a homogeneous matrix (A, C in (-180,180], B in [-90,90]). */
export function matrixFrame(m) {
  const r20 = m[8];
  const b = Math.asin(Math.max(-1, Math.min(1, -r20)));
  let a, c;
  if (Math.abs(Math.cos(b)) < 1e-10) {
    c = 0;
    a = Math.atan2(-m[1], m[5]);
  } else {
    a = Math.atan2(m[4], m[0]);
    c = Math.atan2(m[9], m[10]);
  }
  return { x: m[3], y: m[7], z: m[11], a: a / DEG, b: b / DEG, c: c / DEG };
}

export function translation(m) {
  return [m[3], m[7], m[11]];
}

/**
 * Joint chain of an OPW robot.
 * @param opw {a1,a2,b,c1,c2,c3,c4, offsets[6] (deg), signs[6]}
 * @param axes A1..A6 in degrees
 * @returns {points: [[x,y,z] x 6] base, A2 axis, A3 axis, elbow offset end, wrist point, flange;
 *           flange: 4x4 matrix}
 */
export function opwChain(opw, axes) {
  const offsets = opw.offsets || [0, 0, 0, 0, 0, 0];
  const signs = opw.signs || [1, 1, 1, 1, 1, 1];
  const t = [0, 1, 2, 3, 4, 5].map((i) => (signs[i] || 1) * (axes[i] || 0) * DEG + (offsets[i] || 0) * DEG);
  const { a1, a2, b, c1, c2, c3, c4 } = opw;
  const c1r = Math.cos(t[0]), s1r = Math.sin(t[0]);
  // A point given in the arm plane (x1 along the arm, y lateral b, z up) to $ROBROOT.
  const toBase = (x1, y, z) => [x1 * c1r - y * s1r, x1 * s1r + y * c1r, z];
  const s2 = Math.sin(t[1]), k2 = Math.cos(t[1]);
  const s23 = Math.sin(t[1] + t[2]), k23 = Math.cos(t[1] + t[2]);
  const shoulderX = a1, shoulderZ = c1;
  const elbowX = shoulderX + c2 * s2, elbowZ = shoulderZ + c2 * k2;
  const offX = elbowX + a2 * k23, offZ = elbowZ - a2 * s23;
  const wristX = offX + c3 * s23, wristZ = offZ + c3 * k23;
  const rot = multiply(multiply(multiply(multiply(rotZ(t[0]), rotY(t[1] + t[2])), rotZ(t[3])), rotY(t[4])), rotZ(t[5]));
  const wrist = toBase(wristX, b, wristZ);
  const flange = rot.slice();
  flange[3] = wrist[0] + c4 * rot[2];
  flange[7] = wrist[1] + c4 * rot[6];
  flange[11] = wrist[2] + c4 * rot[10];
  return {
    points: [[0, 0, 0], toBase(shoulderX, 0, shoulderZ), toBase(elbowX, b, elbowZ), toBase(offX, b, offZ), wrist, translation(flange)],
    flange,
  };
}

/** TCP in $WORLD: robroot * flange * tool (robroot defaults to identity). */
export function tcpWorld(opw, axes, tool, robroot) {
  const { flange } = opwChain(opw, axes);
  return multiply(multiply(robroot ? frameMatrix(robroot) : identity(), flange), frameMatrix(tool));
}
