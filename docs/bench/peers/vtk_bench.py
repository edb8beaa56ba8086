import os, sys, time, json, statistics
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

W, H = 1280, 720
src = vtk.vtkSphereSource(); src.SetRadius(1.0)
src.SetThetaResolution(64); src.SetPhiResolution(32)
normals = src  # vtkSphereSource generates point normals
mapper = vtk.vtkPolyDataMapper(); mapper.SetInputConnection(src.GetOutputPort())
actor = vtk.vtkActor(); actor.SetMapper(mapper)
p = actor.GetProperty()
p.SetInterpolationToPhong()
p.SetAmbientColor(0.8, 0.3, 0.2); p.SetAmbient(0.1)
p.SetDiffuseColor(0.8, 0.3, 0.2); p.SetDiffuse(1.0)
p.SetSpecularColor(1, 1, 1); p.SetSpecular(0.5); p.SetSpecularPower(32.0)

ren = vtk.vtkRenderer(); ren.AddActor(actor); ren.SetBackground(0, 0, 0)
ren.AutomaticLightCreationOff(); ren.RemoveAllLights()
light = vtk.vtkLight(); light.SetLightTypeToSceneLight()
light.SetPositional(True); light.SetConeAngle(180.0)
light.SetPosition(2, 3, 4); light.SetFocalPoint(0, 0, 0)
light.SetColor(1, 1, 1); light.SetIntensity(1.0); light.SetAttenuationValues(1, 0, 0)
ren.AddLight(light)
cam = ren.GetActiveCamera()
cam.SetPosition(0, 0, 4); cam.SetFocalPoint(0, 0, 0); cam.SetViewUp(0, 1, 0)
cam.SetViewAngle(45.0); cam.UseHorizontalViewAngleOff()
ren.ResetCameraClippingRange()

rw = vtk.vtkRenderWindow(); rw.SetOffScreenRendering(1); rw.SetMultiSamples(0)
rw.AddRenderer(ren); rw.SetSize(W, H)
w2i = vtk.vtkWindowToImageFilter(); w2i.SetInput(rw)
w2i.SetInputBufferTypeToRGB(); w2i.ReadFrontBufferOff(); w2i.ShouldRerenderOff()

def frame():
    rw.Render()
    w2i.Modified(); w2i.Update()
    img = w2i.GetOutput()
    arr = vtk_to_numpy(img.GetPointData().GetScalars()).reshape(H, W, -1)[::-1].copy()
    return arr

img = frame()  # untimed first frame
caps = rw.ReportCapabilities()
gl = [l for l in caps.splitlines() if "renderer string" in l.lower() or "version string" in l.lower()]
if len(sys.argv) > 1 and sys.argv[1] == "--png":
    import vtk as _v
    wr = vtk.vtkPNGWriter(); wr.SetFileName("vtk.png"); wr.SetInputConnection(w2i.GetOutputPort()); wr.Write()
ts = []
for _ in range(30):
    t0 = time.perf_counter(); a = frame(); ts.append((time.perf_counter() - t0) * 1e3)
print(json.dumps({"peer": "vtk", "version": vtk.vtkVersion.GetVTKVersion(), "window": type(rw).__name__,
                  "gl": gl, "warm_ms": statistics.median(ts), "min_ms": min(ts), "max_ms": max(ts),
                  "shape": list(a.shape), "mean_px": float(a.mean())}))
