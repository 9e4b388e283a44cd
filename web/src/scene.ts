// The 3-D view: cell (robots from their link geometry, tools, table), workpiece, layers.
// World frame: z up, millimetres (as the server answers).
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { TransformControls } from 'three/examples/jsm/controls/TransformControls.js';
import { STLLoader } from 'three/examples/jsm/loaders/STLLoader.js';
import * as BufferGeometryUtils from 'three/examples/jsm/utils/BufferGeometryUtils.js';
import type { CellView, PoseMm, RobotView, ShapeView, SolidView } from './api';

export type DisplayMode = 'smooth' | 'flat' | 'wireframe' | 'normals';

const ROLE_COLOUR: Record<string, number> = { spray: 0xe07b00, dry: 0x2f7fd0, none: 0x888888 };

/** A pose `{pos_mm, quat [w,x,y,z]}` as a three.js matrix. */
export function poseMatrix(p: PoseMm): THREE.Matrix4 {
  const [w, x, y, z] = p.quat;
  const m = new THREE.Matrix4();
  m.compose(new THREE.Vector3(...p.pos_mm), new THREE.Quaternion(x, y, z, w), new THREE.Vector3(1, 1, 1));
  return m;
}

function setFrame(o: THREE.Object3D, f: number[]): void {
  // [x, y, z, w, qx, qy, qz]
  o.position.set(f[0], f[1], f[2]);
  o.quaternion.set(f[4], f[5], f[6], f[3]);
}

/** A mesh from a segment p0→p1 swept by a sphere. */
function capsule(p0: number[], p1: number[], r: number, mat: THREE.Material): THREE.Mesh {
  const a = new THREE.Vector3(...p0);
  const b = new THREE.Vector3(...p1);
  const len = a.distanceTo(b);
  const g = new THREE.CapsuleGeometry(r, Math.max(len, 1e-6), 6, 16);
  const m = new THREE.Mesh(g, mat);
  m.position.copy(a).add(b).multiplyScalar(0.5);
  if (len > 1e-9) {
    m.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), b.clone().sub(a).normalize());
  }
  return m;
}

function cylinder(p0: number[], p1: number[], r: number, mat: THREE.Material): THREE.Mesh {
  const a = new THREE.Vector3(...p0);
  const b = new THREE.Vector3(...p1);
  const len = a.distanceTo(b);
  const m = new THREE.Mesh(new THREE.CylinderGeometry(r, r, Math.max(len, 1e-6), 20), mat);
  m.position.copy(a).add(b).multiplyScalar(0.5);
  if (len > 1e-9) m.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), b.clone().sub(a).normalize());
  return m;
}

function shapeMesh(s: ShapeView, mat: THREE.Material): THREE.Mesh {
  if (s.kind === 'capsule') return capsule(s.p0_mm, s.p1_mm, s.radius_mm, mat);
  const size = s.max_mm.map((v, i) => Math.max(v - s.min_mm[i], 1e-3));
  const m = new THREE.Mesh(new THREE.BoxGeometry(size[0], size[1], size[2]), mat);
  m.position.set(...(s.min_mm.map((v, i) => v + size[i] / 2) as [number, number, number]));
  return m;
}

function solidMesh(s: SolidView, mat: THREE.Material): THREE.Mesh {
  switch (s.kind) {
    case 'cylinder':
      return cylinder(s.from_mm, s.to_mm, s.radius_mm, mat);
    case 'sphere': {
      const m = new THREE.Mesh(new THREE.SphereGeometry(s.radius_mm, 16, 12), mat);
      m.position.set(s.center_mm[0], s.center_mm[1], s.center_mm[2]);
      return m;
    }
    case 'box': {
      const h = s.half_extents_mm;
      const m = new THREE.Mesh(new THREE.BoxGeometry(2 * h[0], 2 * h[1], 2 * h[2]), mat);
      poseMatrix(s.center).decompose(m.position, m.quaternion, m.scale);
      return m;
    }
  }
}

/** One robot: a group per link frame, the tool on the flange. */
export class RobotRig {
  readonly root = new THREE.Group();
  readonly links = new Map<string, THREE.Group>();
  readonly tool = new THREE.Group();
  readonly view: RobotView;
  readonly materials: THREE.MeshStandardMaterial[] = [];

  constructor(view: RobotView) {
    this.view = view;
    this.root.name = `robot ${view.task}`;
    const colour = ROLE_COLOUR[view.role] ?? 0x888888;
    const linkMat = new THREE.MeshStandardMaterial({ color: colour, roughness: 0.55, metalness: 0.1 });
    const baseMat = new THREE.MeshStandardMaterial({ color: 0x555a60, roughness: 0.7 });
    const toolMat = new THREE.MeshStandardMaterial({ color: 0xb0b4b8, roughness: 0.35, metalness: 0.5 });
    this.materials.push(linkMat, baseMat, toolMat);
    for (const lp of view.pose.links) {
      const g = new THREE.Group();
      g.name = `${view.task}/${lp.link}`;
      this.links.set(lp.link, g);
      this.root.add(g);
    }
    for (const c of view.colliders) {
      const g = this.links.get(c.link);
      if (!g) continue;
      g.add(shapeMesh(c, c.link === 'base' ? baseMat : linkMat));
    }
    // The tool rides on the last link at the (fixed) offset link6 → tool0 read at home.
    const lastLink = view.pose.links[view.pose.links.length - 1];
    const carrier = this.links.get(lastLink.link);
    if (carrier) {
      const off = poseMatrix(lastLink).invert().multiply(poseMatrix(view.pose.tool0));
      off.decompose(this.tool.position, this.tool.quaternion, this.tool.scale);
      for (const s of view.tool.geometry) this.tool.add(solidMesh(s, toolMat));
      // The TCP as a small cone pointing along the tool's z (spray direction).
      const tcp = new THREE.Mesh(new THREE.ConeGeometry(12, 40, 12), new THREE.MeshBasicMaterial({ color: 0x00c060 }));
      poseMatrix(view.tool.tcp).decompose(tcp.position, tcp.quaternion, tcp.scale);
      tcp.quaternion.multiply(new THREE.Quaternion().setFromUnitVectors(new THREE.Vector3(0, 1, 0), new THREE.Vector3(0, 0, -1)));
      tcp.name = 'tcp';
      this.tool.add(tcp);
      carrier.add(this.tool);
    }
    this.setLinkPoses(view.pose.links);
  }

  setLinkPoses(links: { link: string; pos_mm: number[]; quat: number[] }[]): void {
    for (const l of links) {
      const g = this.links.get(l.link);
      if (!g) continue;
      g.position.set(l.pos_mm[0], l.pos_mm[1], l.pos_mm[2]);
      g.quaternion.set(l.quat[1], l.quat[2], l.quat[3], l.quat[0]);
    }
  }

  /** Frames `[x,y,z,w,qx,qy,qz]` in `names` order. */
  setFrames(names: string[], frames: number[][]): void {
    names.forEach((n, i) => {
      const g = this.links.get(n);
      if (g && frames[i]) setFrame(g, frames[i]);
    });
  }

  setGun(on: boolean): void {
    const tcp = this.tool.getObjectByName('tcp') as THREE.Mesh | undefined;
    if (tcp) (tcp.material as THREE.MeshBasicMaterial).color.set(on ? 0xff2020 : 0x00c060);
  }

  highlight(on: boolean): void {
    for (const m of this.materials) m.emissive.set(on ? 0x333300 : 0x000000);
  }
}

/** A layer: a named group with a checkbox. */
export interface Layer { id: string; label: string; group: THREE.Group; available: boolean; note?: string }

export class CellScene {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly camera: THREE.PerspectiveCamera;
  readonly controls: OrbitControls;
  readonly robots = new Map<string, RobotRig>();
  readonly layers = new Map<string, Layer>();
  workpiece: THREE.Mesh | null = null;
  /** The drag gizmo (translate or rotate), attached to one object at a time. */
  readonly gizmo: TransformControls;
  /** What the gizmo moves, and what to do when a drag ends. */
  private dragged: { id: string; object: THREE.Object3D; onEnd: (delta: THREE.Matrix4) => void } | null = null;
  private pivot: THREE.Object3D | null = null;
  private marked: Uint8Array | null = null;
  private highlighted: Uint8Array | null = null;
  private underCoated: Uint8Array | null = null;
  private normalsLines: THREE.LineSegments | null = null;
  private mode: DisplayMode = 'smooth';
  private baseColours: Float32Array | null = null;
  private dirty = true;
  frames = 0;

  constructor(canvas: HTMLCanvasElement) {
    // preserveDrawingBuffer: tests read the pixels back.
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.scene.background = new THREE.Color(0xeef1f4);
    this.camera = new THREE.PerspectiveCamera(40, 1, 10, 100000);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(3500, -4200, 3000);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.target.set(0, 0, 700);
    this.controls.addEventListener('change', () => (this.dirty = true));
    this.gizmo = new TransformControls(this.camera, canvas);
    this.gizmo.setSpace('world');
    this.gizmo.addEventListener('change', () => (this.dirty = true));
    this.gizmo.addEventListener('objectChange', () => this.pivot?.userData.follow?.());
    this.gizmo.addEventListener('dragging-changed', (e) => {
      this.controls.enabled = !e.value;
      // A drag's end: the object's transform since it was attached is the move.
      if (!e.value && this.dragged) {
        this.dragged.object.updateMatrix();
        this.dragged.onEnd(this.dragged.object.matrix.clone());
      }
    });
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(2000, -3000, 5000);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(8000, 40, 0xb8c0c8, 0xd0d6dc);
    grid.rotation.x = Math.PI / 2;
    this.scene.add(grid);
    this.scene.add(new THREE.AxesHelper(500));
    this.scene.add(this.gizmo.getHelper());
    for (const [id, label] of [
      ['robots', 'robots and tools'],
      ['table', 'table'],
      ['workpiece', 'workpiece'],
      ['patches', 'patches (coloured)'],
      ['paths', 'paths (gun on)'],
      ['transitions', 'transitions (gun off)'],
      ['targets', 'targets'],
      ['trace', 'TCP trace'],
      ['coating', 'film thickness'],
      ['undercoat', 'under-coated regions'],
    ] as const) {
      const group = new THREE.Group();
      group.name = `layer ${id}`;
      this.scene.add(group);
      this.layers.set(id, { id, label, group, available: false });
    }
    const resize = () => this.resize();
    window.addEventListener('resize', resize);
    this.resize();
    const loop = () => {
      requestAnimationFrame(loop);
      this.controls.update();
      if (this.dirty) {
        this.renderer.render(this.scene, this.camera);
        this.dirty = false;
        this.frames++;
      }
    };
    loop();
  }

  invalidate(): void {
    this.dirty = true;
  }

  /** The object the gizmo moves for a cell object: a robot's rig, the table or the workpiece
   *  layer; each sits at the identity until moved, so its transform is the move in the world. */
  dragTarget(id: string): THREE.Object3D | null {
    if (id === 'holder') return this.layer('table').group;
    if (id === 'workpiece') return this.layer('workpiece').group;
    return this.robots.get(id)?.root ?? null;
  }

  /** Attach the gizmo to cell object `id` (`null`: detach); `onEnd` gets the object's move in
   *  the world (mm, all moves since it was drawn) after every drag. The gizmo sits at the
   *  centre of the object's box, so it rotates the object about its middle. */
  attachGizmo(id: string | null, mode: 'translate' | 'rotate', onEnd: (delta: THREE.Matrix4) => void): boolean {
    const object = id === null ? null : this.dragTarget(id);
    this.gizmo.detach();
    if (this.pivot) this.scene.remove(this.pivot);
    this.pivot = null;
    this.dragged = null;
    if (object && id !== null) {
      const centre = new THREE.Box3().setFromObject(object).getCenter(new THREE.Vector3());
      const pivot = new THREE.Object3D();
      pivot.position.copy(centre);
      pivot.updateMatrix();
      this.scene.add(pivot);
      object.updateMatrix();
      // object = pivot · pivot₀⁻¹ · object₀ while dragging.
      const rest = pivot.matrix.clone().invert().multiply(object.matrix);
      pivot.userData.follow = () => {
        pivot.updateMatrix();
        const m = pivot.matrix.clone().multiply(rest);
        m.decompose(object.position, object.quaternion, object.scale);
        object.updateMatrix();
      };
      this.gizmo.attach(pivot);
      this.gizmo.setMode(mode);
      this.pivot = pivot;
      this.dragged = { id, object, onEnd };
    }
    this.dirty = true;
    return object !== null;
  }

  /** Where the gizmo's centre is on the canvas (CSS pixels from its top left), for tests. */
  gizmoOnCanvas(): [number, number] | null {
    if (!this.pivot) return null;
    const p = this.pivot.getWorldPosition(new THREE.Vector3()).project(this.camera);
    const c = this.renderer.domElement;
    return [((p.x + 1) / 2) * c.clientWidth, ((1 - p.y) / 2) * c.clientHeight];
  }

  /** Where the middle of the workpiece's box is on the canvas (CSS pixels), for tests. */
  workpieceOnCanvas(): [number, number] | null {
    if (!this.workpiece) return null;
    const p = new THREE.Box3().setFromObject(this.workpiece).getCenter(new THREE.Vector3()).project(this.camera);
    const c = this.renderer.domElement;
    return [((p.x + 1) / 2) * c.clientWidth, ((1 - p.y) / 2) * c.clientHeight];
  }

  /** The workpiece triangle under a point of the canvas (client pixels), or null. */
  pickTriangle(clientX: number, clientY: number): number | null {
    if (!this.workpiece) return null;
    const c = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - c.left) / c.width) * 2 - 1, -((clientY - c.top) / c.height) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, this.camera);
    const hit = ray.intersectObject(this.workpiece, false)[0];
    return hit?.faceIndex ?? null;
  }

  /**
   * The workpiece triangles facing the camera whose centres lie in a rectangle of the canvas
   * (client pixels, any two opposite corners): a box selection.
   */
  trianglesInRect(x0: number, y0: number, x1: number, y1: number): number[] {
    const m = this.workpiece;
    if (!m) return [];
    const c = this.renderer.domElement.getBoundingClientRect();
    const [left, right] = [Math.min(x0, x1), Math.max(x0, x1)];
    const [top, bottom] = [Math.min(y0, y1), Math.max(y0, y1)];
    m.updateMatrixWorld();
    const pos = m.geometry.getAttribute('position');
    const eye = this.camera.getWorldPosition(new THREE.Vector3());
    const a = new THREE.Vector3();
    const b = new THREE.Vector3();
    const d = new THREE.Vector3();
    const centre = new THREE.Vector3();
    const out: number[] = [];
    for (let t = 0; t < pos.count / 3; t++) {
      a.fromBufferAttribute(pos, 3 * t).applyMatrix4(m.matrixWorld);
      b.fromBufferAttribute(pos, 3 * t + 1).applyMatrix4(m.matrixWorld);
      d.fromBufferAttribute(pos, 3 * t + 2).applyMatrix4(m.matrixWorld);
      centre.copy(a).add(b).add(d).divideScalar(3);
      const normal = b.sub(a).cross(d.sub(a));
      if (normal.dot(a.copy(eye).sub(centre)) <= 0) continue;
      const p = centre.project(this.camera);
      const x = c.left + ((p.x + 1) / 2) * c.width;
      const y = c.top + ((1 - p.y) / 2) * c.height;
      if (p.z < 1 && x >= left && x <= right && y >= top && y <= bottom) out.push(t);
    }
    return out;
  }

  /** Where the centre of workpiece triangle `t` is, in client pixels (for tests). */
  triangleOnScreen(t: number): [number, number] | null {
    const m = this.workpiece;
    if (!m) return null;
    const pos = m.geometry.getAttribute('position');
    if (3 * t + 2 >= pos.count) return null;
    const centre = new THREE.Vector3();
    for (let k = 0; k < 3; k++) centre.add(new THREE.Vector3().fromBufferAttribute(pos, 3 * t + k));
    const p = centre.divideScalar(3).applyMatrix4(m.matrixWorld).project(this.camera);
    const c = this.renderer.domElement.getBoundingClientRect();
    return [c.left + ((p.x + 1) / 2) * c.width, c.top + ((1 - p.y) / 2) * c.height];
  }

  /** Triangles to mark (faces left out of spraying), drawn dark red over every colouring. */
  setMarked(marked: Uint8Array | null): void {
    this.marked = marked;
    this.applyColours();
  }

  /** Triangles to highlight (the region of a feasibility reason), drawn orange on top. */
  setHighlighted(mask: Uint8Array | null): void {
    this.highlighted = mask;
    this.applyColours();
  }

  /** The id of the object the gizmo is attached to. */
  get draggedId(): string | null {
    return this.dragged?.id ?? null;
  }

  resize(): void {
    const c = this.renderer.domElement;
    const w = c.clientWidth || 800;
    const h = c.clientHeight || 600;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.dirty = true;
  }

  layer(id: string): Layer {
    const l = this.layers.get(id);
    if (!l) throw new Error(`no layer ${id}`);
    return l;
  }

  clearLayer(id: string): THREE.Group {
    const g = this.layer(id).group;
    for (const c of [...g.children]) {
      g.remove(c);
      c.traverse((o) => {
        const m = o as THREE.Mesh;
        m.geometry?.dispose?.();
      });
    }
    return g;
  }

  setLayerVisible(id: string, on: boolean): void {
    this.layer(id).group.visible = on;
    if (id === 'patches' || id === 'coating' || id === 'undercoat') this.applyColours();
    this.dirty = true;
  }

  setCell(cell: CellView): void {
    const rg = this.clearLayer('robots');
    this.robots.clear();
    for (const r of cell.robots) {
      const rig = new RobotRig(r);
      this.robots.set(r.task, rig);
      rg.add(rig.root);
    }
    this.layer('robots').available = true;
    const tg = this.clearLayer('table');
    // The new table pose is in its frame: the layer itself goes back to where it was.
    tg.matrix.identity();
    tg.matrix.decompose(tg.position, tg.quaternion, tg.scale);
    const t = cell.table;
    const top = 40;
    const mat = new THREE.MeshStandardMaterial({ color: 0x9c8a70, roughness: 0.8 });
    const legMat = new THREE.MeshStandardMaterial({ color: 0x6f6a64, roughness: 0.8 });
    const frame = new THREE.Group();
    poseMatrix(t.pose).decompose(frame.position, frame.quaternion, frame.scale);
    const plate = new THREE.Mesh(new THREE.BoxGeometry(t.top_size_mm[0], t.top_size_mm[1], top), mat);
    plate.position.z = -top / 2;
    frame.add(plate);
    const legH = Math.max(t.height_mm - top, 1);
    const pedestal = new THREE.Mesh(
      new THREE.BoxGeometry(t.top_size_mm[0] * 0.35, t.top_size_mm[1] * 0.35, legH),
      legMat,
    );
    pedestal.position.z = -top - legH / 2;
    frame.add(pedestal);
    tg.add(frame);
    this.layer('table').available = true;
    this.dirty = true;
  }

  async setWorkpiece(stl: ArrayBuffer): Promise<void> {
    const g = this.clearLayer('workpiece');
    g.matrix.identity();
    g.matrix.decompose(g.position, g.quaternion, g.scale);
    this.normalsLines = null;
    const raw = new STLLoader().parse(stl);
    raw.deleteAttribute('normal');
    // Indexed, with per-face colours possible: keep it non-indexed (a colour per corner).
    const geom = raw.index ? raw.toNonIndexed() : raw;
    geom.computeVertexNormals();
    const n = geom.getAttribute('position').count;
    const colours = new Float32Array(n * 3).fill(0.78);
    geom.setAttribute('color', new THREE.BufferAttribute(colours, 3));
    this.baseColours = colours.slice();
    const mat = new THREE.MeshStandardMaterial({ vertexColors: true, roughness: 0.6, metalness: 0.05, side: THREE.DoubleSide });
    const mesh = new THREE.Mesh(geom, mat);
    mesh.name = 'workpiece';
    g.add(mesh);
    this.workpiece = mesh;
    this.layer('workpiece').available = true;
    this.setDisplayMode(this.mode);
  }

  /** Triangles of the workpiece mesh. */
  get triangles(): number {
    return this.workpiece ? this.workpiece.geometry.getAttribute('position').count / 3 : 0;
  }

  /** Smooth normals (vertices welded) or flat ones (per face). */
  setDisplayMode(mode: DisplayMode): void {
    this.mode = mode;
    const m = this.workpiece;
    if (!m) return;
    const mat = m.material as THREE.MeshStandardMaterial;
    mat.wireframe = mode === 'wireframe';
    mat.flatShading = mode === 'flat';
    mat.needsUpdate = true;
    if (mode === 'smooth') {
      // Smooth shading needs shared normals: weld by position, then copy back per corner.
      const welded = BufferGeometryUtils.mergeVertices(m.geometry.clone().deleteAttribute('color').deleteAttribute('normal'), 1e-3);
      welded.computeVertexNormals();
      const smooth = welded.toNonIndexed().getAttribute('normal');
      if (smooth.count === m.geometry.getAttribute('position').count) m.geometry.setAttribute('normal', smooth);
    } else {
      m.geometry.computeVertexNormals();
    }
    if (this.normalsLines) {
      this.normalsLines.parent?.remove(this.normalsLines);
      this.normalsLines.geometry.dispose();
      this.normalsLines = null;
    }
    if (mode === 'normals') {
      // One face normal per triangle (at most 20 000 drawn), 15 mm long.
      const pos = m.geometry.getAttribute('position');
      const tris = pos.count / 3;
      const step = Math.max(1, Math.ceil(tris / 20000));
      const pts: number[] = [];
      const a = new THREE.Vector3(), b = new THREE.Vector3(), c = new THREE.Vector3();
      for (let t = 0; t < tris; t += step) {
        a.fromBufferAttribute(pos, 3 * t);
        b.fromBufferAttribute(pos, 3 * t + 1);
        c.fromBufferAttribute(pos, 3 * t + 2);
        const ctr = a.clone().add(b).add(c).multiplyScalar(1 / 3);
        const nrm = b.clone().sub(a).cross(c.clone().sub(a)).normalize().multiplyScalar(15);
        pts.push(ctr.x, ctr.y, ctr.z, ctr.x + nrm.x, ctr.y + nrm.y, ctr.z + nrm.z);
      }
      const lg = new THREE.BufferGeometry();
      lg.setAttribute('position', new THREE.Float32BufferAttribute(pts, 3));
      this.normalsLines = new THREE.LineSegments(lg, new THREE.LineBasicMaterial({ color: 0x1060ff }));
      this.layer('workpiece').group.add(this.normalsLines);
    }
    this.dirty = true;
  }

  private facePatch: Int32Array | null = null;
  private faceValue: { values: Float32Array; min: number; max: number } | null = null;

  /** Per-face patch ids (negative: not painted). */
  setPatches(facePatch: Int32Array | null): void {
    this.facePatch = facePatch;
    this.layer('patches').available = facePatch !== null;
    this.applyColours();
  }

  /** Per-face film thickness (µm) for the heat map. */
  setCoating(values: Float32Array | null): { min: number; max: number } | null {
    if (!values) {
      this.faceValue = null;
      this.layer('coating').available = false;
      this.applyColours();
      return null;
    }
    let min = Infinity, max = -Infinity;
    for (const v of values) if (Number.isFinite(v)) { min = Math.min(min, v); max = Math.max(max, v); }
    if (!(max >= min)) { min = 0; max = 1; }
    this.faceValue = { values, min, max };
    this.layer('coating').available = true;
    this.applyColours();
    return { min, max };
  }

  /** Triangles whose film is below the coverage threshold, drawn magenta over the colouring
   * while the under-coated layer is shown (`null` or none: the layer has nothing). */
  setUnderCoated(mask: Uint8Array | null): void {
    this.underCoated = mask;
    this.layer('undercoat').available = mask !== null && mask.some((v) => v !== 0);
    this.applyColours();
  }

  /** Workpiece colours: film thickness over patches over plain grey, as the layers say. */
  applyColours(): void {
    const m = this.workpiece;
    if (!m || !this.baseColours) return;
    const attr = m.geometry.getAttribute('color') as THREE.BufferAttribute;
    const col = attr.array as Float32Array;
    col.set(this.baseColours);
    const tris = col.length / 9;
    const c = new THREE.Color();
    const coatOn = this.faceValue && this.layer('coating').group.visible;
    const patchOn = this.facePatch && this.layer('patches').group.visible;
    const underOn = this.layer('undercoat').group.visible;
    for (let t = 0; t < tris; t++) {
      let have = false;
      if (coatOn && this.faceValue && t < this.faceValue.values.length) {
        const { values, min, max } = this.faceValue;
        heat((values[t] - min) / Math.max(max - min, 1e-12), c);
        have = Number.isFinite(values[t]);
      } else if (patchOn && this.facePatch && t < this.facePatch.length) {
        const p = this.facePatch[t];
        if (p >= 0) c.setHSL(((p * 0.618034) % 1 + 1) % 1, 0.65, 0.55);
        else c.setRGB(0.35, 0.35, 0.35);
        have = true;
      }
      if (underOn && this.underCoated && this.underCoated[t]) {
        c.setRGB(0.85, 0.0, 0.85);
        have = true;
      }
      if (this.marked && this.marked[t]) {
        c.setRGB(0.45, 0.08, 0.08);
        have = true;
      }
      if (this.highlighted && this.highlighted[t]) {
        c.setRGB(1.0, 0.55, 0.0);
        have = true;
      }
      if (have) for (let k = 0; k < 3; k++) c.toArray(col, 9 * t + 3 * k);
    }
    attr.needsUpdate = true;
    this.dirty = true;
  }

  /** Frame the visible scene. */
  fitView(): void {
    const box = new THREE.Box3();
    for (const l of this.layers.values()) if (l.group.visible && l.group.children.length) box.expandByObject(l.group);
    if (box.isEmpty()) return;
    const c = box.getCenter(new THREE.Vector3());
    const r = box.getSize(new THREE.Vector3()).length() / 2;
    const d = r / Math.sin(THREE.MathUtils.degToRad(this.camera.fov / 2)) * 0.85;
    const dir = new THREE.Vector3(0.55, -0.7, 0.45).normalize();
    this.camera.position.copy(c).addScaledVector(dir, d);
    this.controls.target.copy(c);
    this.camera.near = Math.max(d / 1000, 1);
    this.camera.far = d * 20;
    this.camera.updateProjectionMatrix();
    this.controls.update();
    this.dirty = true;
  }
}

/** Blue → cyan → green → yellow → red. */
export function heat(f: number, out: THREE.Color): THREE.Color {
  const x = Math.min(Math.max(f, 0), 1);
  return out.setHSL((1 - x) * 0.66, 0.9, 0.5);
}

/** A polyline of points (mm) as a line object. */
export function polyline(pts: number[], colour: number, dashed = false): THREE.Line {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(pts, 3));
  const mat = dashed
    ? new THREE.LineDashedMaterial({ color: colour, dashSize: 20, gapSize: 12 })
    : new THREE.LineBasicMaterial({ color: colour });
  const l = new THREE.Line(g, mat);
  if (dashed) l.computeLineDistances();
  return l;
}
