import sys, time, json, statistics
import numpy as np
import wgpu, pygfx as gfx
from rendercanvas.offscreen import RenderCanvas

W, H = 1280, 720
canvas = RenderCanvas(size=(W, H), pixel_ratio=1)
renderer = gfx.WgpuRenderer(canvas, pixel_ratio=1)  # no 2x supersampling
scene = gfx.Scene()
scene.add(gfx.Background.from_color("#000"))
geo = gfx.sphere_geometry(radius=1.0, width_segments=64, height_segments=32)
mat = gfx.MeshPhongMaterial(color=(0.8, 0.3, 0.2), specular=(0.5, 0.5, 0.5), shininess=32,
                            emissive=(0, 0, 0))
mat.flat_shading = False
scene.add(gfx.Mesh(geo, mat))
scene.add(gfx.AmbientLight((1, 1, 1), 0.1))
pl = gfx.PointLight((1, 1, 1), intensity=1.0, distance=0, decay=0)
pl.local.position = (2, 3, 4)
scene.add(pl)
cam = gfx.PerspectiveCamera(45, 1)  # aspect=1 + landscape view => vertical fov = 45 deg
cam.local.position = (0, 0, 4)
cam.look_at((0, 0, 0))
canvas.request_draw(lambda: renderer.render(scene, cam))

def frame():
    return np.asarray(canvas.draw())

img = frame()  # untimed first frame
if len(sys.argv) > 1 and sys.argv[1] == "--png":
    import vtk
    from vtk.util.numpy_support import numpy_to_vtk
    a = np.ascontiguousarray(img[::-1, :, :3])
    vi = vtk.vtkImageData(); vi.SetDimensions(W, H, 1)
    vi.GetPointData().SetScalars(numpy_to_vtk(a.reshape(-1, 3), deep=True))
    wr = vtk.vtkPNGWriter(); wr.SetFileName("pygfx.png"); wr.SetInputData(vi); wr.Write()
ts = []
for _ in range(30):
    t0 = time.perf_counter(); a = frame(); ts.append((time.perf_counter() - t0) * 1e3)
dev = renderer.device
info = dev.adapter.info
print(json.dumps({"peer": "pygfx", "pygfx": gfx.__version__, "wgpu_py": wgpu.__version__,
                  "adapter": dict(info), "renderer_pixel_ratio": renderer.pixel_ratio,
                  "warm_ms": statistics.median(ts), "min_ms": min(ts), "max_ms": max(ts),
                  "shape": list(a.shape), "mean_px": float(a[..., :3].mean())}, default=str))
