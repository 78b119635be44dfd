// The robot's forward camera: one distance per column from the server, drawn as walls whose
// height falls with distance, and the leak as a red cylinder when it is in view.
const WALL_M = 1.2;      // obstacles are drawn this tall
const EYE_M = 0.25;      // the camera's height above the floor
const LEAK_M = 0.6;      // the leak's cylinder (thesis Fig. 4.22b)

export function drawCamera(canvas, camera, fovDeg, blocked) {
  const ctx = canvas.getContext("2d");
  const w = canvas.width, h = canvas.height, horizon = h / 2;
  const half = (fovDeg * Math.PI) / 360;
  const focal = w / 2 / Math.tan(half);
  ctx.fillStyle = "#3b4650";
  ctx.fillRect(0, 0, w, horizon);
  ctx.fillStyle = "#b9b3a7";
  ctx.fillRect(0, horizon, w, h - horizon);
  if (!camera) return;
  const n = camera.ranges.length, col = w / n;
  camera.ranges.forEach((r, i) => {
    if (r === null) return;
    const angle = half - (i + 0.5) * (2 * half / n);
    const depth = Math.max(r * Math.cos(angle), 0.05);
    const top = horizon - (focal * (WALL_M - EYE_M)) / depth;
    const bottom = horizon + (focal * EYE_M) / depth;
    const shade = Math.round(220 * Math.max(0.15, 1 - depth / 12));
    ctx.fillStyle = `rgb(${shade}, ${shade}, ${Math.round(shade * 0.92)})`;
    ctx.fillRect(Math.floor(i * col), top, Math.ceil(col), bottom - top);
  });
  if (camera.leak) {
    const [bearing, distance] = camera.leak;
    const depth = Math.max(distance * Math.cos(bearing), 0.05);
    const u = w / 2 - focal * Math.tan(bearing);
    const width = Math.max(3, (focal * 0.2) / depth);
    const top = horizon - (focal * (LEAK_M - EYE_M)) / depth;
    const bottom = horizon + (focal * EYE_M) / depth;
    ctx.fillStyle = "#e53935";
    ctx.fillRect(u - width / 2, top, width, bottom - top);
  }
  if (blocked) {
    ctx.fillStyle = "rgba(198, 40, 40, 0.85)";
    ctx.fillRect(0, h - 22, w, 22);
    ctx.fillStyle = "#fff";
    ctx.font = "bold 13px system-ui";
    ctx.fillText("BUMPER: obstacle ahead", 8, h - 7);
  }
}
