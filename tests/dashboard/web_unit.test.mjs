// Unit tests of the page's pure modules under node's test runner: OPW forward kinematics against
// the KRL manual's home pose, frames, and FOLD parsing.
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { frameMatrix, matrixFrame, multiply, opwChain, tcpWorld } from '../../cell/dashboard/web/kin.js';
import { parseFolds } from '../../cell/dashboard/web/program.js';

const KR6_2 = { a1: 260, a2: -125, b: 0, c1: 675, c2: 680, c3: 670, c4: 95, offsets: [0, 90, 0, 0, 0, 0], signs: [-1, 1, 1, -1, 1, -1] };
const close = (a, b, tol, what) => assert.ok(Math.abs(a - b) <= tol, `${what}: got ${a}, expected ${b} (tolerance ${tol})`);

test('kr6-2 home pose is {X 1025, Y 0, Z 1480, A 0, B 90, C 0} (manual 3.2.3)', () => {
  const { flange } = opwChain(KR6_2, [0, -90, 90, 0, 0, 0]);
  const f = matrixFrame(flange);
  close(f.x, 1025, 1e-9, 'X');
  close(f.y, 0, 1e-9, 'Y');
  close(f.z, 1480, 1e-9, 'Z');
  close(f.b, 90, 1e-9, 'B');
  // At B = 90 (gimbal lock) only A - C is defined: A + (-C) = 0 here.
  close(f.a - f.c, 0, 1e-9, 'A - C');
});

test('joint chain is continuous: last point is the flange, link lengths match the model', () => {
  for (const axes of [[0, -90, 90, 0, 0, 0], [30, -60, 45, 10, 20, 30], [-120, -20, 110, -90, 45, 170]]) {
    const { points, flange } = opwChain(KR6_2, axes);
    assert.deepEqual(points[5].map((v) => Math.round(v * 1e6)), [flange[3], flange[7], flange[11]].map((v) => Math.round(v * 1e6)));
    close(Math.hypot(...points[2].map((v, i) => v - points[1][i])), KR6_2.c2, 1e-9, 'upper arm c2');
    close(Math.hypot(...points[4].map((v, i) => v - points[3][i])), KR6_2.c3, 1e-9, 'forearm c3');
    close(points[1][2], KR6_2.c1, 1e-9, 'shoulder height c1');
  }
});

test('A1 turns against the right-hand rule (sign -1): A1 = +90 puts the arm at -Y', () => {
  const { flange } = opwChain(KR6_2, [90, -90, 90, 0, 0, 0]);
  close(flange[3], 0, 1e-9, 'X');
  close(flange[7], -1025, 1e-9, 'Y');
});

test('frame round trip and tool offset', () => {
  const f = { x: 530, y: 710, z: 855, a: 140, b: 20, c: -30 };
  const g = matrixFrame(frameMatrix(f));
  for (const k of Object.keys(f)) close(g[k], f[k], 1e-9, k);
  const tcp = tcpWorld(KR6_2, [0, -90, 90, 0, 0, 0], { x: 0, y: 0, z: 100 });
  // Flange z axis points along +X at home (B 90): a 100 mm tool adds 100 mm in X.
  close(tcp[3], 1125, 1e-9, 'TCP X');
  const m = multiply(frameMatrix({ a: 90 }), frameMatrix({ x: 1 }));
  close(m[7], 1, 1e-12, 'Rz(90) x -> y');
});

test('FOLDs: names, nesting, ranges and lines outside folds', () => {
  const text = ['DEF T( )', ';FOLD INI;%{PE}%V3', '  ;FOLD INNER', 'X=1', '  ;ENDFOLD', ';ENDFOLD (INI)', 'PTP HOME', 'END', ''].join('\n');
  const tree = parseFolds(text);
  assert.equal(tree.length, 4);
  assert.deepEqual(tree[0], { kind: 'line', line: 1, text: 'DEF T( )' });
  const ini = tree[1];
  assert.equal(ini.kind, 'fold');
  assert.equal(ini.name, 'INI');
  assert.equal(ini.line, 2);
  assert.equal(ini.end, 6);
  assert.equal(ini.children[0].name, 'INNER');
  assert.equal(ini.children[0].end, 5);
  assert.deepEqual(ini.children[0].children, [{ kind: 'line', line: 4, text: 'X=1' }]);
  assert.deepEqual(tree.slice(2).map((n) => n.line), [7, 8]);
});

test('an unterminated FOLD ends at the last line', () => {
  const tree = parseFolds(';FOLD A\nX=1\nY=2');
  assert.equal(tree[0].end, 3);
  assert.equal(tree[0].children.length, 2);
});
