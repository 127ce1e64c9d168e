//! Argument groups shared by several subcommands.

use crate::io::{CellDataMode, HexSplit, LoadedMesh, ReadOptions};

/// Which mesh to load.
#[derive(clap::Args, Debug, Clone)]
pub struct MeshArgs {
    /// Mesh file (.off, .vtk, .vtu, PLOT3D xyz .bin) or built-in name (see `docs/formats.md`);
    /// default: the built-in Marschner–Lobb mesh.
    pub mesh: Option<String>,
    /// Scalar array to render (VTK array name, or a PLOT3D quantity such as `density`).
    #[arg(long)]
    pub scalar: Option<String>,
    /// How hexahedra are split into tets.
    #[arg(long, value_enum, default_value_t = HexSplit::Five)]
    pub split: HexSplit,
    /// How cell-centred data becomes a per-vertex scalar.
    #[arg(long, value_enum, default_value_t = CellDataMode::Average)]
    pub cell_data: CellDataMode,
}

/// The built-in default mesh of the main job.
pub const DEFAULT_MESH: &str = "builtin:marschner-lobb";

impl MeshArgs {
    pub fn load(&self) -> anyhow::Result<LoadedMesh> {
        let spec = self.mesh.as_deref().unwrap_or(DEFAULT_MESH);
        Ok(crate::io::read_mesh(
            spec,
            &ReadOptions {
                scalar: self.scalar.clone(),
                split: self.split,
                cell_data: self.cell_data,
            },
        )?)
    }
}

/// A scene: the mesh, its transfer function and the camera (`render`, `bench`, `view`).
#[derive(clap::Args, Debug, Clone)]
pub struct SceneArgs {
    #[command(flatten)]
    pub mesh: MeshArgs,
    #[command(flatten)]
    pub tf: TfArgs,
    #[command(flatten)]
    pub camera: CameraArgs,
}

/// A [`SceneArgs`] loaded.
pub struct Scene {
    pub loaded: LoadedMesh,
    pub camera: crate::Camera,
    pub tf: crate::TransferFunction,
}

impl SceneArgs {
    /// Loads the mesh, then fits (or reads and checks) the camera and builds the TF
    /// over the mesh's scalar range and bounds.
    pub fn load(&self) -> anyhow::Result<Scene> {
        let loaded = self.mesh.load()?;
        let bounds = loaded.mesh.bounds();
        let camera = self.camera.camera(bounds)?;
        let tf = self.tf.load(loaded.mesh.scalar_range(), bounds)?;
        Ok(Scene { loaded, camera, tf })
    }
}

/// Which transfer function.
#[derive(clap::Args, Debug, Clone)]
pub struct TfArgs {
    /// Transfer function: `builtin:rainbow|grey-ramp|peaks`, a ptkit TF JSON file, or a
    /// ParaView colour-map preset JSON (`FILE.json#Name` picks one of a list). Default:
    /// builtin:rainbow scaled to the mesh (see docs/formats.md).
    #[arg(long = "tf", value_name = "SPEC")]
    pub tf: Option<String>,
    /// World units per opacity "unit distance" (τ = opacity / D) for built-ins and
    /// ParaView presets. Default: 1 for preset files (VTK's default); the bounding-box
    /// diagonal / 4 for built-ins.
    #[arg(long, value_name = "D")]
    pub unit_distance: Option<f64>,
    /// Texels of the 1-D TF table the GPU samples (≥ 2, and at most the adapter's 1-D
    /// texture size: 16384 on lavapipe).
    #[arg(long, default_value_t = 256, value_name = "N")]
    pub tf_table_size: usize,
}

impl TfArgs {
    pub fn load(
        &self,
        scalar_range: (f64, f64),
        mesh_bounds: ([f64; 3], [f64; 3]),
    ) -> anyhow::Result<crate::TransferFunction> {
        if self.tf_table_size < 2 {
            anyhow::bail!(
                "--tf-table-size {} is too small (need at least 2)",
                self.tf_table_size
            );
        }
        let spec = self.tf.as_deref().unwrap_or("builtin:rainbow");
        let d = match self.unit_distance {
            Some(d) => d,
            None if spec.starts_with("builtin:") => {
                crate::tf_io::default_unit_distance(mesh_bounds)
            }
            None => 1.0,
        };
        Ok(crate::tf_io::load_tf(spec, scalar_range, d)?)
    }
}

/// Image size `WxH`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Size {
    pub width: u32,
    pub height: u32,
}

/// Largest image side accepted (wgpu's default max texture dimension is 8192).
pub const MAX_SIDE: u32 = 16384;

impl std::str::FromStr for Size {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        // `N` alone is a square.
        let (w, h) = s
            .split_once(['x', 'X'])
            .or_else(|| s.trim().parse::<u32>().is_ok().then_some((s, s)))
            .ok_or_else(|| format!("`{s}`: expected WIDTHxHEIGHT or N, e.g. 512x512"))?;
        let side = |v: &str| -> Result<u32, String> {
            let n: u32 = v
                .trim()
                .parse()
                .map_err(|_| format!("`{s}`: `{v}` is not a positive integer"))?;
            if n == 0 || n > MAX_SIDE {
                return Err(format!(
                    "`{s}`: each side must be 1..={MAX_SIDE} pixels, got {n}"
                ));
            }
            Ok(n)
        };
        Ok(Size {
            width: side(w)?,
            height: side(h)?,
        })
    }
}

/// Where the camera is.
#[derive(clap::Args, Debug, Clone)]
pub struct CameraArgs {
    /// Image size WIDTHxHEIGHT in pixels (default 512x512, or the camera file's).
    #[arg(long, value_name = "WxH")]
    pub size: Option<Size>,
    /// Degrees about +y; 0 looks along −z.
    #[arg(long, default_value_t = 30.0, allow_hyphen_values = true)]
    pub azimuth: f64,
    /// Degrees above the horizontal; positive looks down on the mesh.
    #[arg(long, default_value_t = 20.0, allow_hyphen_values = true)]
    pub elevation: f64,
    /// Magnification: 1 fits the bounding sphere to the shorter image side.
    #[arg(long, default_value_t = 1.0)]
    pub zoom: f64,
    /// Perspective projection (30° vertical field of view) instead of orthographic.
    #[arg(long)]
    pub perspective: bool,
    /// A camera JSON file (the serde form of `Camera`, see docs/conventions.md);
    /// overrides the fit flags. `--size` still overrides its image size.
    #[arg(long, value_name = "FILE.json")]
    pub camera: Option<std::path::PathBuf>,
}

impl CameraArgs {
    pub fn camera(&self, bounds: ([f64; 3], [f64; 3])) -> anyhow::Result<crate::Camera> {
        if let Some(path) = &self.camera {
            let text = std::fs::read_to_string(path)
                .map_err(|e| anyhow::anyhow!("{}: cannot read: {e}", path.display()))?;
            let mut c: crate::Camera = serde_json::from_str(&text).map_err(|e| {
                anyhow::anyhow!(
                    "{}: line {}, column {}: {e}",
                    path.display(),
                    e.line(),
                    e.column()
                )
            })?;
            if let Some(s) = self.size {
                c.width = s.width;
                c.height = s.height;
            }
            validate_camera(&c).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
            return Ok(c);
        }
        for (name, v) in [("--azimuth", self.azimuth), ("--elevation", self.elevation)] {
            if !v.is_finite() {
                anyhow::bail!("{name} must be finite, got {v}");
            }
        }
        if !(self.zoom.is_finite() && self.zoom > 0.0) {
            anyhow::bail!("--zoom must be positive and finite, got {}", self.zoom);
        }
        let (lo, hi) = bounds;
        if !lo.iter().chain(&hi).all(|c| c.is_finite()) {
            anyhow::bail!("cannot fit a camera to non-finite bounds {bounds:?}");
        }
        let s = self.size.unwrap_or(Size {
            width: 512,
            height: 512,
        });
        let c = crate::Camera::fit(
            bounds,
            self.azimuth,
            self.elevation,
            self.zoom,
            s.width,
            s.height,
            self.perspective,
        );
        validate_camera(&c)?;
        Ok(c)
    }
}

/// A usable camera: finite, orthonormal right-handed frame (right = forward × up),
/// a non-empty image and a positive projection.
pub fn validate_camera(c: &crate::Camera) -> anyhow::Result<()> {
    if c.width == 0 || c.height == 0 || c.width > MAX_SIDE || c.height > MAX_SIDE {
        anyhow::bail!(
            "camera image {}x{} is impossible (each side 1..={MAX_SIDE})",
            c.width,
            c.height
        );
    }
    let v = [c.eye, c.forward, c.up, c.right];
    if !v.iter().flatten().all(|x| x.is_finite()) {
        anyhow::bail!("camera has non-finite vectors");
    }
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let tol = 1e-6;
    for (n, a) in [("forward", c.forward), ("up", c.up), ("right", c.right)] {
        if (dot(a, a) - 1.0).abs() > tol {
            anyhow::bail!("camera `{n}` is not of unit length");
        }
    }
    if dot(c.forward, c.up).abs() > tol
        || dot(c.forward, c.right).abs() > tol
        || dot(c.up, c.right).abs() > tol
    {
        anyhow::bail!("camera frame is not orthogonal");
    }
    let f = c.forward;
    let u = c.up;
    let x = [
        f[1] * u[2] - f[2] * u[1],
        f[2] * u[0] - f[0] * u[2],
        f[0] * u[1] - f[1] * u[0],
    ];
    if dot(x, c.right) < 1.0 - tol {
        anyhow::bail!("camera `right` must equal forward × up");
    }
    match c.projection {
        crate::Projection::Orthographic { half_height }
            if !(half_height.is_finite() && half_height > 0.0) =>
        {
            anyhow::bail!("orthographic half_height must be positive, got {half_height}")
        }
        crate::Projection::Perspective { fov_y_deg } if !(fov_y_deg > 0.0 && fov_y_deg < 180.0) => {
            anyhow::bail!("perspective fov_y_deg must be in (0, 180), got {fov_y_deg}")
        }
        _ => Ok(()),
    }
}
