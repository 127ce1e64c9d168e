#!/usr/bin/env python3
"""VTK's unstructured-grid ray caster, or its projected-tetrahedra mapper, on the scene
`ptkit render` draws by default.

    python benches/vtk_raycast.py MESH.vtu --integrator preint --threads 2 [--size 512]
    python benches/vtk_raycast.py MESH.vtu --mapper pt --renders 6 [--size 512]

MESH.vtu comes from `ptkit convert MESH OUT.vtu` (one point scalar). The scene matches
ptkit's defaults (docs/formats.md, src/tf_io.rs `default_tf`, reference camera.rs
`Camera::fit`): orthographic camera at azimuth 30°, elevation 20°, the bounding sphere
fitted to the image height; `builtin:rainbow` over the scalar range (blue, cyan, green,
yellow, red at 0, ¼, ½, ¾, 1; opacity 0.1 → 1) with unit distance = bounding-box
diagonal / 4. VTK integrates its own approximation (the integrator named), so the image
is the same scene, not the same numbers.

Prints one JSON line: the first Render()'s wall and process-CPU seconds (it builds the
mapper's cell structures, as ptkit's oracle builds its bins), a second Render()'s, and
the integrator; with `--renders N`, every Render()'s wall seconds and the median of all
but the first. `--mapper pt`: `vtkProjectedTetrahedraMapper` (VTK's OpenGL one, the
seed's algorithm on the same Mesa) instead of the ray caster.
Run it under `/usr/bin/time -v` for the peak RSS. Offscreen through EGL:
`VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow`.
"""

import argparse
import json
import math
import time

import vtk

INTEGRATORS = {
    "preint": "vtkUnstructuredGridPreIntegration",
    "partial-preint": "vtkUnstructuredGridPartialPreIntegration",
    "linear": "vtkUnstructuredGridLinearRayIntegrator",
    "homogeneous": "vtkUnstructuredGridHomogeneousRayIntegrator",
}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mesh")
    ap.add_argument("--integrator", choices=sorted(INTEGRATORS), default="preint")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--png", help="write the image here")
    ap.add_argument("--mapper", choices=["raycast", "pt"], default="raycast")
    ap.add_argument("--renders", type=int, default=2, help="Render() calls, at least 2")
    a = ap.parse_args()

    t_load = time.perf_counter()
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(a.mesh)
    reader.Update()
    grid = reader.GetOutput()
    load_s = time.perf_counter() - t_load
    scalars = grid.GetPointData().GetScalars() or grid.GetPointData().GetArray(0)
    grid.GetPointData().SetScalars(scalars)
    lo, hi = scalars.GetRange()
    b = grid.GetBounds()
    diag = math.sqrt((b[1] - b[0]) ** 2 + (b[3] - b[2]) ** 2 + (b[5] - b[4]) ** 2)

    colour = vtk.vtkColorTransferFunction()
    opacity = vtk.vtkPiecewiseFunction()
    for u, rgb, op in [
        (0.0, (0.0, 0.0, 1.0), 0.1),
        (0.25, (0.0, 1.0, 1.0), 0.325),
        (0.5, (0.0, 1.0, 0.0), 0.55),
        (0.75, (1.0, 1.0, 0.0), 0.775),
        (1.0, (1.0, 0.0, 0.0), 1.0),
    ]:
        s = lo + (hi - lo) * u
        colour.AddRGBPoint(s, *rgb)
        opacity.AddPoint(s, op)
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(colour)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(diag / 4.0 if diag > 0 else 1.0)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()

    if a.mapper == "pt":
        mapper = vtk.vtkProjectedTetrahedraMapper()
        mapper.SetInputData(grid)
    else:
        mapper = vtk.vtkUnstructuredGridVolumeRayCastMapper()
        mapper.SetInputData(grid)
        mapper.SetNumberOfThreads(a.threads)
        mapper.SetRayIntegrator(getattr(vtk, INTEGRATORS[a.integrator])())
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)

    ren = vtk.vtkRenderer()
    ren.AddVolume(volume)
    ren.SetBackground(0, 0, 0)
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(a.size, a.size)
    win.AddRenderer(ren)

    # Camera::fit: eye at centre + 2r·back, back = (cos el sin az, sin el, cos el cos az),
    # orthographic half height r (zoom 1, square image).
    c = [(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2]
    r = max(diag / 2, 1e-300)
    az, el = math.radians(30.0), math.radians(20.0)
    back = [math.cos(el) * math.sin(az), math.sin(el), math.cos(el) * math.cos(az)]
    cam = ren.GetActiveCamera()
    cam.SetFocalPoint(*c)
    cam.SetPosition(*[c[i] + 2 * r * back[i] for i in range(3)])
    cam.SetViewUp(0, 1, 0)
    cam.ParallelProjectionOn()
    cam.SetParallelScale(r)
    ren.ResetCameraClippingRange()

    # Wall and process CPU (all threads) seconds: on a shared machine the CPU seconds
    # are the steadier measure of work.
    t, c = time.perf_counter(), time.process_time()
    win.Render()
    first_s, first_cpu = time.perf_counter() - t, time.process_time() - c
    t, c = time.perf_counter(), time.process_time()
    win.Render()
    second_s, second_cpu = time.perf_counter() - t, time.process_time() - c
    renders = [first_s, second_s]
    for _ in range(max(a.renders, 2) - 2):
        t = time.perf_counter()
        win.Render()
        renders.append(time.perf_counter() - t)
    warm = sorted(renders[1:])

    if a.png:
        grab = vtk.vtkWindowToImageFilter()
        grab.SetInput(win)
        grab.Update()
        w = vtk.vtkPNGWriter()
        w.SetFileName(a.png)
        w.SetInputConnection(grab.GetOutputPort())
        w.Write()

    print(json.dumps({
        "mesh": a.mesh,
        "tets": grid.GetNumberOfCells(),
        "mapper": mapper.GetClassName(),
        "integrator": INTEGRATORS[a.integrator] if a.mapper == "raycast" else None,
        "threads": a.threads,
        "size": a.size,
        "load_s": round(load_s, 3),
        "first_render_s": round(first_s, 3),
        "first_render_cpu_s": round(first_cpu, 3),
        "second_render_s": round(second_s, 3),
        "second_render_cpu_s": round(second_cpu, 3),
        "renders_s": [round(x, 4) for x in renders],
        "median_after_first_s": round(warm[len(warm) // 2], 4),
        "vtk": vtk.vtkVersion.GetVTKVersion(),
    }))


if __name__ == "__main__":
    main()
