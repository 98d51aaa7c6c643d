// The 3D scene of the map view (three.js): the mission's coloured 3D map as points (binary
// PLY from the station, parsed with three's PLYLoader), the robots' trails as lines, their
// current poses as arrows, and a 1 m floor grid; z up, x and y the mission frame of the 2D
// map, so the default view from the south shows x to the right and y away from the viewer.
// Orbit controls (left drag rotates, right drag pans, wheel zooms). Loaded lazily by
// view3d.ts: this module is the only one that imports three.js, so it stays out of the
// dashboard's first bundle. Renders on demand (a change of data, camera or size), never in a
// continuous loop.
import {
  BufferAttribute,
  BufferGeometry,
  Color,
  ConeGeometry,
  Group,
  LineBasicMaterial,
  LineSegments,
  Line,
  Mesh,
  MeshBasicMaterial,
  PerspectiveCamera,
  Points,
  PointsMaterial,
  Scene,
  Vector3,
  WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { PLYLoader } from 'three/addons/loaders/PLYLoader.js';
import { robotColor } from './colors';

export interface Pose3dMarker {
  id: number;
  x: number;
  y: number;
  theta: number;
  alive: boolean;
}

export type Layer3d = 'map' | 'trails' | 'robots' | 'grid';

/** What the last PLY held; `points` = 0 for a valid file without vertices. */
export interface PlyStats {
  points: number;
  parseMs: number;
}

const BACKGROUND = 0x1d2127; // the 2D map's background
const GRID_MAJOR = 0x3a424d;
const GRID_MINOR = 0x2a3038;
const VOXEL_M = 0.04; // the station's voxel size order: points are drawn at least this big
const MIN_POINT_PX = 1.6; // and never thinner than this on screen
const TRAIL_Z = 0.03; // trails just above the floor
const ROBOT_Z = 0.25;

/** Owns the WebGL context; one per page, created when the 3D view first opens. */
export class Scene3d {
  private readonly renderer_: WebGLRenderer;
  private readonly scene_ = new Scene();
  private readonly camera_: PerspectiveCamera;
  private readonly controls_: OrbitControls;
  private readonly loader_ = new PLYLoader();
  private readonly pointsMaterial_: PointsMaterial;
  private points_: Points | null = null;
  private readonly trails_ = new Group();
  private readonly robots_ = new Group();
  private grid_: LineSegments | null = null;
  private gridKey_ = '';
  private readonly robotGeometry_ = new ConeGeometry(0.18, 0.5, 12);
  private readonly robotMaterials_ = new Map<number, MeshBasicMaterial>();
  private readonly trailMaterials_ = new Map<number, LineBasicMaterial>();
  private readonly layers_: Record<Layer3d, boolean> = {
    map: true,
    trails: true,
    robots: true,
    grid: true,
  };
  private frame_ = 0;
  private userMoved_ = false;
  private framedOnRobots_ = false; // before the first points, the view looks at the robots once
  private renders_ = 0;
  private lastRenderMs_ = 0;

  constructor(private readonly canvas: HTMLCanvasElement) {
    // preserveDrawingBuffer lets tests and screenshots read the picture back between frames.
    this.renderer_ = new WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer_.setClearColor(new Color(BACKGROUND), 1);
    this.camera_ = new PerspectiveCamera(50, 1, 0.05, 2000);
    this.camera_.up.set(0, 0, 1);
    this.camera_.position.set(0, -20, 20);
    this.controls_ = new OrbitControls(this.camera_, canvas);
    this.controls_.enableDamping = false;
    this.controls_.screenSpacePanning = true;
    this.controls_.maxPolarAngle = Math.PI * 0.495; // never below the floor
    this.controls_.addEventListener('change', () => this.invalidate());
    this.controls_.addEventListener('start', () => {
      this.userMoved_ = true;
    });
    this.pointsMaterial_ = new PointsMaterial({
      size: VOXEL_M,
      sizeAttenuation: true,
      vertexColors: true,
    });
    this.scene_.add(this.trails_, this.robots_);
    this.setGrid_(-10, -10, 10, 10);
  }

  get renders(): number {
    return this.renders_;
  }

  /** Wall time of the last frame's draw call (ms). */
  get lastRenderMs(): number {
    return this.lastRenderMs_;
  }

  get pointCount(): number {
    return this.points_?.geometry.getAttribute('position').count ?? 0;
  }

  /** Replaces the map's points by the vertices of a binary or ASCII PLY (x y z, red green blue). */
  setPly(buffer: ArrayBuffer): PlyStats {
    const t0 = performance.now();
    const geometry = this.loader_.parse(buffer);
    const position = geometry.getAttribute('position');
    const count = position ? position.count : 0;
    if (count > 0 && !geometry.getAttribute('color')) {
      geometry.dispose();
      throw new Error('map3d.ply has no red/green/blue vertex properties');
    }
    this.clearPoints();
    if (count > 0) {
      geometry.computeBoundingBox();
      this.points_ = new Points(geometry, this.pointsMaterial_);
      this.points_.name = 'map3d';
      this.scene_.add(this.points_);
      const box = geometry.boundingBox!;
      this.setGrid_(box.min.x, box.min.y, box.max.x, box.max.y);
      this.frame(false); // follows the growing map until the operator moves the camera
    } else {
      geometry.dispose();
    }
    this.invalidate();
    return { points: count, parseMs: performance.now() - t0 };
  }

  /** Removes the map's points (a mission without 3D data yet). */
  clearPoints(): void {
    if (!this.points_) return;
    this.scene_.remove(this.points_);
    this.points_.geometry.dispose();
    this.points_ = null;
    this.invalidate();
  }

  /** Trails as flat [t, x, y, …] per robot (trails.ts). */
  setTrails(trails: Iterable<[number, readonly number[]]>): void {
    for (const child of this.trails_.children) (child as Line).geometry.dispose();
    this.trails_.clear();
    for (const [id, trail] of trails) {
      const n = Math.floor(trail.length / 3);
      if (n < 2) continue;
      const xyz = new Float32Array(n * 3);
      for (let i = 0; i < n; ++i) {
        xyz[3 * i] = trail[3 * i + 1]!;
        xyz[3 * i + 1] = trail[3 * i + 2]!;
        xyz[3 * i + 2] = TRAIL_Z;
      }
      const geometry = new BufferGeometry();
      geometry.setAttribute('position', new BufferAttribute(xyz, 3));
      this.trails_.add(new Line(geometry, this.trailMaterial_(id)));
    }
    this.invalidate();
  }

  /** The robots' current poses as arrows along their heading. */
  setRobots(robots: readonly Pose3dMarker[]): void {
    while (this.robots_.children.length > robots.length) {
      this.robots_.remove(this.robots_.children.at(-1)!);
    }
    robots.forEach((r, i) => {
      let mesh = this.robots_.children[i] as Mesh | undefined;
      if (!mesh) {
        mesh = new Mesh(this.robotGeometry_);
        this.robots_.add(mesh);
      }
      mesh.material = this.robotMaterial_(r.id, r.alive);
      mesh.position.set(r.x, r.y, ROBOT_Z);
      // The cone points along +y; turn it to lie along the heading (theta from +x, CCW).
      mesh.rotation.set(0, 0, r.theta - Math.PI / 2);
      mesh.userData['robot'] = r.id;
    });
    if (!this.framedOnRobots_ && !this.points_ && robots.length > 0) {
      let [x0, y0, x1, y1] = [Infinity, Infinity, -Infinity, -Infinity];
      for (const r of robots) {
        x0 = Math.min(x0, r.x);
        y0 = Math.min(y0, r.y);
        x1 = Math.max(x1, r.x);
        y1 = Math.max(y1, r.y);
      }
      this.setGrid_(x0 - 10, y0 - 10, x1 + 10, y1 + 10);
      this.framedOnRobots_ = true;
      this.frame(false);
    }
    this.invalidate();
  }

  setLayer(layer: Layer3d, visible: boolean): void {
    // The map's material is shared by every reloaded point set; the grid is rebuilt with it.
    if (layer === 'map') this.pointsMaterial_.visible = visible;
    else if (layer === 'trails') this.trails_.visible = visible;
    else if (layer === 'robots') this.robots_.visible = visible;
    else if (this.grid_) this.grid_.visible = visible;
    this.layers_[layer] = visible;
    this.invalidate();
  }

  /** Looks at the map (or the robots) from the south, 40° above the floor. */
  frame(userAsked: boolean): void {
    if (userAsked) this.userMoved_ = false;
    if (this.userMoved_) return;
    const box = this.points_?.geometry.boundingBox;
    let centre: Vector3;
    let radius: number;
    if (box) {
      centre = new Vector3().addVectors(box.min, box.max).multiplyScalar(0.5);
      centre.z = 0;
      radius = Math.max(3, 0.5 * Math.hypot(box.max.x - box.min.x, box.max.y - box.min.y));
    } else {
      const robots = this.robots_.children;
      centre = new Vector3();
      for (const r of robots) centre.add(r.position);
      if (robots.length > 0) centre.multiplyScalar(1 / robots.length);
      centre.z = 0;
      radius = 8;
    }
    const fov = (this.camera_.fov * Math.PI) / 180;
    const distance = (radius / Math.sin(fov / 2)) * 0.85;
    const elevation = (40 * Math.PI) / 180;
    this.camera_.position.set(
      centre.x,
      centre.y - distance * Math.cos(elevation),
      distance * Math.sin(elevation),
    );
    this.controls_.target.copy(centre);
    this.controls_.update();
    this.invalidate();
  }

  resize(cssWidth: number, cssHeight: number): void {
    const w = Math.max(1, Math.floor(cssWidth));
    const h = Math.max(1, Math.floor(cssHeight));
    this.renderer_.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer_.setSize(w, h, false);
    this.camera_.aspect = w / h;
    this.camera_.updateProjectionMatrix();
    this.invalidate();
  }

  invalidate(): void {
    if (this.frame_) return;
    this.frame_ = requestAnimationFrame(() => {
      this.frame_ = 0;
      this.render_();
    });
  }

  /** Draws now (tests and the first frame after a load); returns the draw's wall time in ms. */
  renderNow(): number {
    if (this.frame_) {
      cancelAnimationFrame(this.frame_);
      this.frame_ = 0;
    }
    this.render_();
    return this.lastRenderMs_;
  }

  private render_(): void {
    // Points stay at least MIN_POINT_PX wide at the orbit target's distance.
    const distance = this.camera_.position.distanceTo(this.controls_.target);
    const heightPx = this.canvas.clientHeight || this.canvas.height || 1;
    const metresPerPx =
      (2 * distance * Math.tan((this.camera_.fov * Math.PI) / 360)) / Math.max(1, heightPx);
    this.pointsMaterial_.size = Math.max(VOXEL_M, MIN_POINT_PX * metresPerPx);
    const t0 = performance.now();
    this.renderer_.render(this.scene_, this.camera_);
    // Reading one pixel waits for the GPU (SwiftShader in tests) so the figure is the draw's.
    const gl = this.renderer_.getContext();
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
    this.lastRenderMs_ = performance.now() - t0;
    ++this.renders_;
  }

  /** A grid of 1 m cells (5 m lines brighter) on z = 0 covering the box, in whole 5 m steps. */
  private setGrid_(x0: number, y0: number, x1: number, y1: number): void {
    const step = 5;
    const gx0 = Math.floor(x0 / step - 1) * step;
    const gy0 = Math.floor(y0 / step - 1) * step;
    const gx1 = Math.ceil(x1 / step + 1) * step;
    const gy1 = Math.ceil(y1 / step + 1) * step;
    const key = `${gx0},${gy0},${gx1},${gy1}`;
    if (key === this.gridKey_) return;
    this.gridKey_ = key;
    if (this.grid_) {
      this.scene_.remove(this.grid_);
      this.grid_.geometry.dispose();
    }
    const xyz: number[] = [];
    const rgb: number[] = [];
    const major = new Color(GRID_MAJOR);
    const minor = new Color(GRID_MINOR);
    const line = (ax: number, ay: number, bx: number, by: number, c: Color) => {
      xyz.push(ax, ay, 0, bx, by, 0);
      rgb.push(c.r, c.g, c.b, c.r, c.g, c.b);
    };
    for (let x = gx0; x <= gx1; ++x) line(x, gy0, x, gy1, x % step === 0 ? major : minor);
    for (let y = gy0; y <= gy1; ++y) line(gx0, y, gx1, y, y % step === 0 ? major : minor);
    const geometry = new BufferGeometry();
    geometry.setAttribute('position', new BufferAttribute(new Float32Array(xyz), 3));
    geometry.setAttribute('color', new BufferAttribute(new Float32Array(rgb), 3));
    this.grid_ = new LineSegments(geometry, new LineBasicMaterial({ vertexColors: true }));
    this.grid_.name = 'grid';
    this.grid_.visible = this.layers_.grid;
    this.grid_.renderOrder = -1;
    this.scene_.add(this.grid_);
  }

  private trailMaterial_(id: number): LineBasicMaterial {
    let m = this.trailMaterials_.get(id);
    if (!m) {
      m = new LineBasicMaterial({ color: new Color(robotColor(id)) });
      this.trailMaterials_.set(id, m);
    }
    return m;
  }

  private robotMaterial_(id: number, alive: boolean): MeshBasicMaterial {
    const key = alive ? id : -1 - id;
    let m = this.robotMaterials_.get(key);
    if (!m) {
      const c = new Color(robotColor(id));
      if (!alive) c.multiplyScalar(0.35);
      m = new MeshBasicMaterial({ color: c });
      this.robotMaterials_.set(key, m);
    }
    return m;
  }
}
