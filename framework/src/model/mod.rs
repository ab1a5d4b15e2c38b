//! models: a YAML file → a positioned tree ([`node`]) → typed elements built through the
//! [`registry`] → the immutable [`Model`] (topology, parameters, layout of the state, initial
//! state). What changes during a run lives in [`crate::engine::Data`], never here.

pub mod build;
pub mod expr;
pub mod node;
pub mod overrides;
pub mod registry;
pub mod sections;

use crate::body::Body;
use crate::force::{ForceElement, MarkerId};
use crate::frame::ReferenceFrame;
use crate::joint::JointSpec;
use crate::math::{rot_axis, Matrix3, Vector3};
use crate::{Error, Result};
use node::{Node, Pos};
use registry::Kind;
use std::cell::RefCell;

pub use build::{load, load_str};
pub use sections::{IntegratorSpec, OutputSpec, PlotSpec, Scenario};

/// What a marker is attached to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Owner {
    Frame(usize),
    Body(usize),
}

/// A named point with axes on a frame or body.
#[derive(Clone, Debug)]
pub struct Marker {
    /// `owner/name` (or `owner` for the owner's origin)
    pub name: String,
    pub owner: Owner,
    /// position in the owner's axes (m)
    pub position: Vector3<f64>,
    /// marker axes → owner axes
    pub rot: Matrix3<f64>,
    /// on a flexible body: moves with the material at `position` (markers a model declares);
    /// false: rides on the reference frame (the owner's origin, the centre-of-mass markers)
    pub material: bool,
    /// on a flexible body: also turns with the material's small rotation (rotation fields), so
    /// that moments on the marker work on the modes; false: turns with the frame
    pub rotates: bool,
}

/// The joint that moves a body relative to its parent.
#[derive(Clone, Debug)]
pub struct JointEntry {
    pub name: String,
    pub spec: JointSpec,
    pub parent: Owner,
    /// parent-side joint frame P in the parent (m, rotation)
    pub p_pos: Vector3<f64>,
    pub p_rot: Matrix3<f64>,
    /// child-side joint frame C in the body (m, rotation)
    pub c_pos: Vector3<f64>,
    pub c_rot: Matrix3<f64>,
}

/// A body with its joint and its place in the state.
pub struct BodyEntry {
    pub name: String,
    pub body: Box<dyn Body>,
    pub joint: JointEntry,
    /// first position / velocity coordinate of the joint in `y`
    pub q_off: usize,
    pub v_off: usize,
    /// own coordinates of a flexible body, right after the joint's (positions at
    /// `q_off + n_q`, velocities at `v_off + n_v` of the joint); 0 for a rigid body
    pub n_e: usize,
    /// velocity indices of every joint between this body and its root frame, own last
    pub ancestors: Vec<usize>,
    /// tree component (bodies coupled through joints) the body belongs to
    pub component: usize,
}

/// A force element with its place in the state.
pub struct ForceEntry {
    pub name: String,
    pub element: Box<dyn ForceElement>,
    /// first internal state in `z`
    pub z_off: usize,
    pub channels: Vec<String>,
}

/// A tree of bodies connected by joints to one frame; its velocities are `v[v_start..v_end]`.
#[derive(Clone, Debug)]
pub struct Component {
    pub v_start: usize,
    pub v_end: usize,
    pub bodies: Vec<usize>,
}

/// The built model: immutable during a run.
pub struct Model {
    pub name: String,
    /// the file it came from ("<string>" for in-memory models)
    pub file: String,
    /// SHA-256 of the model text (hex), for the run manifest
    pub hash: String,
    /// the `--set` overrides applied
    pub overrides: Vec<String>,
    /// frame 0 is `world`
    pub frames: Vec<(String, Box<dyn ReferenceFrame>)>,
    /// bodies in topological order (parents before children)
    pub bodies: Vec<BodyEntry>,
    pub markers: Vec<Marker>,
    pub forces: Vec<ForceEntry>,
    pub components: Vec<Component>,
    /// per marker: the basis fields at its point if it sits on a flexible body
    pub marker_shapes: Vec<Option<crate::body::flexible::MarkerShape>>,
    pub n_q: usize,
    pub n_v: usize,
    pub n_z: usize,
    /// initial state `[q, v, z]`
    pub y0: Vec<f64>,
    pub integrator: IntegratorSpec,
    pub outputs: OutputSpec,
    pub scenario: Scenario,
    /// the variant of `scenario.equilibrium_overrides` whose static equilibrium starts the run
    pub equilibrium_variant: Option<Box<Model>>,
}

impl BodyEntry {
    /// positions of the joint and the body's own coordinates in `q`
    pub fn q_range(&self) -> std::ops::Range<usize> {
        self.q_off..self.q_off + self.joint.spec.n_q() + self.n_e
    }
    /// own positions (in `q`) and velocities (in `v`) of a flexible body
    pub fn own_q(&self) -> std::ops::Range<usize> {
        let s = self.q_off + self.joint.spec.n_q();
        s..s + self.n_e
    }
    pub fn own_v(&self) -> std::ops::Range<usize> {
        let s = self.v_off + self.joint.spec.n_v();
        s..s + self.n_e
    }
}

impl Model {
    /// dimension of the state `y = [q, v, z]`
    pub fn dim(&self) -> usize {
        self.n_q + self.n_v + self.n_z
    }

    /// whether the jacobian uses the element's analytic blocks: stateless elements with a
    /// jacobian whose markers all sit on rigid bodies or frames (the marker-jacobian mapping
    /// knows only joint coordinates; elements on flexible bodies are differenced)
    pub fn force_is_analytic(&self, f: &ForceEntry) -> bool {
        f.element.has_jacobian()
            && f.element.n_states() == 0
            && f.element
                .markers()
                .iter()
                .all(|&m| match self.markers[m].owner {
                    Owner::Body(b) => self.bodies[b].n_e == 0,
                    Owner::Frame(_) => true,
                })
    }

    /// index of a body by name
    pub fn body(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// index of a force element by name
    pub fn force(&self, name: &str) -> Option<usize> {
        self.forces.iter().position(|f| f.name == name)
    }

    /// index of a marker by its full name (`body/marker` or `body`)
    pub fn marker(&self, name: &str) -> Option<MarkerId> {
        self.markers.iter().position(|m| m.name == name)
    }

    /// which body (and which of its coordinates) an index into `y` belongs to, for messages
    pub fn describe_state_index(&self, i: usize) -> String {
        if i < self.n_q + self.n_v {
            let (v_part, j) = if i < self.n_q {
                (false, i)
            } else {
                (true, i - self.n_q)
            };
            for b in &self.bodies {
                let (off, n) = if v_part {
                    (b.v_off, b.joint.spec.n_v())
                } else {
                    (b.q_off, b.joint.spec.n_q())
                };
                let what = if v_part { "velocity" } else { "position" };
                if j >= off && j < off + n {
                    return format!("body `{}` {what} coordinate {}", b.name, j - off);
                }
                if j >= off + n && j < off + n + b.n_e {
                    let names = b
                        .body
                        .flexible()
                        .map(|f| f.coordinate_names())
                        .unwrap_or_default();
                    let k = j - off - n;
                    return format!(
                        "body `{}` own {what} coordinate `{}`",
                        b.name,
                        names.get(k).cloned().unwrap_or_else(|| k.to_string())
                    );
                }
            }
        } else {
            let j = i - self.n_q - self.n_v;
            for f in &self.forces {
                if j >= f.z_off && j < f.z_off + f.element.n_states() {
                    return format!(
                        "internal state {} of force element `{}`",
                        j - f.z_off,
                        f.name
                    );
                }
            }
        }
        format!("state index {i}")
    }
}

/// An orientation in a model file: Cardan angles `[a, b, c]` (rad, `R = Rx(a) Ry(b) Rz(c)`)
/// or a full rotation matrix (rows).
#[derive(Clone, Debug, serde::Deserialize)]
#[serde(untagged)]
pub enum Orientation {
    Cardan([f64; 3]),
    Matrix([[f64; 3]; 3]),
}

impl Default for Orientation {
    fn default() -> Self {
        Orientation::Cardan([0.0; 3])
    }
}

impl Orientation {
    pub fn matrix(&self) -> Matrix3<f64> {
        match self {
            Orientation::Cardan([a, b, c]) => rot_axis(0, *a) * rot_axis(1, *b) * rot_axis(2, *c),
            Orientation::Matrix(m) => Matrix3::from_fn(|i, j| m[i][j]),
        }
    }
}

/// Initial world pose of a frame or body (for defaults such as a spring's free length).
#[derive(Clone, Debug)]
pub(crate) struct InitialPose {
    pub r: Vector3<f64>,
    pub rot: Matrix3<f64>,
}

/// What a type's builder sees: its parameters (with positions for error messages) and the
/// parts of the model built before it.
pub struct BuildContext<'a> {
    pub(crate) file: &'a str,
    pub(crate) node: &'a Node,
    pub(crate) name: &'a str,
    pub(crate) kind: Kind,
    pub(crate) reserved: &'a [&'a str],
    pub(crate) markers: Option<&'a RefCell<Vec<Marker>>>,
    pub(crate) frame_names: &'a [String],
    pub(crate) body_names: &'a [String],
    pub(crate) body_masses: &'a [(f64, Vector3<f64>)],
    pub(crate) frame_poses: &'a [InitialPose],
    pub(crate) body_poses: &'a [InitialPose],
}

impl<'a> BuildContext<'a> {
    /// name of the element being built
    pub fn element_name(&self) -> &str {
        self.name
    }

    /// folder of the model file: relative file names in parameters are resolved against it
    pub fn model_dir(&self) -> std::path::PathBuf {
        std::path::Path::new(self.file)
            .parent()
            .map(|p| p.to_path_buf())
            .unwrap_or_default()
    }

    /// the element's own parameters as a typed struct (`deny_unknown_fields` recommended):
    /// an unknown field or a wrong value is reported at its line and column
    pub fn params<T: serde::de::DeserializeOwned>(&self) -> Result<T> {
        let mut json = self.node.to_json();
        if let Some(obj) = json.as_object_mut() {
            for k in self.reserved {
                obj.remove(*k);
            }
        }
        serde_path_to_error::deserialize::<_, T>(json).map_err(|e| {
            let path = e.path().to_string();
            let pos = self.node.locate(&path);
            let inner = e.into_inner().to_string();
            self.error_pos(
                pos,
                format!(
                    "{}: {}",
                    if path == "." {
                        "parameters".into()
                    } else {
                        format!("`{path}`")
                    },
                    inner
                ),
            )
        })
    }

    /// the context of entry `index` of the list parameter `key` (an element made of
    /// sub-elements, each with its own parameters): its `params` and errors refer to that
    /// entry's lines, markers resolve as for the element
    pub fn entry(&self, key: &str, index: usize) -> Result<BuildContext<'a>> {
        let list = self
            .node
            .get(key)
            .ok_or_else(|| self.error_at("", format!("missing `{key}`")))?;
        let node = match &list.value {
            node::Value::Seq(items) => items
                .get(index)
                .ok_or_else(|| self.error_at(key, format!("has no entry {index}")))?,
            _ => return Err(self.error_at(key, "must be a list".into())),
        };
        Ok(BuildContext {
            node,
            reserved: &[],
            ..*self
        })
    }

    /// number of entries of the list parameter `key` (0 when absent or not a list)
    pub fn entries(&self, key: &str) -> usize {
        match self.node.get(key).map(|n| &n.value) {
            Some(node::Value::Seq(items)) => items.len(),
            _ => 0,
        }
    }

    /// the element's parameters as raw JSON (for plugins that take serialized parameters)
    pub fn params_json(&self) -> serde_json::Value {
        let mut json = self.node.to_json();
        if let Some(obj) = json.as_object_mut() {
            for k in self.reserved {
                obj.remove(*k);
            }
        }
        json
    }

    fn error_pos(&self, pos: Pos, msg: String) -> Error {
        Error::Model {
            file: self.file.to_string(),
            line: pos.line,
            column: pos.column,
            message: format!("{} `{}`: {msg}", kind_word(self.kind), self.name),
        }
    }

    /// an error at parameter `key` (or at the element when `key` is empty or absent)
    pub fn error_at(&self, key: &str, msg: String) -> Error {
        let pos = self.node.key_pos(key).unwrap_or(self.node.pos);
        let msg = if key.is_empty() {
            msg
        } else {
            format!("`{key}`: {msg}")
        };
        self.error_pos(pos, msg)
    }

    /// require `value > 0` and finite
    pub fn positive(&self, key: &str, value: f64) -> Result<()> {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(self.error_at(key, format!("must be positive and finite, got {value}")))
        }
    }

    /// require `value ≥ 0` and finite
    pub fn non_negative(&self, key: &str, value: f64) -> Result<()> {
        if value.is_finite() && value >= 0.0 {
            Ok(())
        } else {
            Err(self.error_at(key, format!("must be non-negative and finite, got {value}")))
        }
    }

    /// `x`, `y`, `z` → 0, 1, 2
    pub fn axis(&self, key: &str, s: &str) -> Result<usize> {
        match s {
            "x" => Ok(0),
            "y" => Ok(1),
            "z" => Ok(2),
            _ => Err(self.error_at(key, format!("unknown axis `{s}` (use x, y or z)"))),
        }
    }

    /// resolve a marker reference: `body/marker`, `frame/marker`, or a body or frame name
    /// alone for its origin
    pub fn marker(&self, key: &str, reference: &str) -> Result<MarkerId> {
        let markers = self
            .markers
            .ok_or_else(|| self.error_at(key, "markers are not available here".into()))?;
        let list = markers.borrow();
        if let Some(i) = list.iter().position(|m| m.name == reference) {
            return Ok(i);
        }
        let owner_name = reference.split('/').next().unwrap_or("");
        let known_owner = self
            .body_names
            .iter()
            .chain(self.frame_names)
            .any(|n| n == owner_name);
        let msg = if known_owner {
            format!("`{owner_name}` has no marker `{reference}`")
        } else {
            format!("unknown body or frame `{owner_name}` in marker reference `{reference}`")
        };
        Err(self.error_at(key, msg))
    }

    /// a marker at every body's centre of mass, with the body masses (for gravity)
    pub fn com_markers(&self) -> (Vec<MarkerId>, Vec<f64>) {
        let Some(markers) = self.markers else {
            return (Vec::new(), Vec::new());
        };
        let mut list = markers.borrow_mut();
        let mut ids = Vec::new();
        let mut masses = Vec::new();
        for (b, (m, com)) in self.body_masses.iter().enumerate() {
            let name = format!("{}/com", self.body_names[b]);
            let id = match list.iter().position(|x| x.name == name) {
                Some(i) => i,
                None => {
                    list.push(Marker {
                        name,
                        owner: Owner::Body(b),
                        position: *com,
                        rot: Matrix3::identity(),
                        material: false,
                        rotates: false,
                    });
                    list.len() - 1
                }
            };
            ids.push(id);
            masses.push(*m);
        }
        (ids, masses)
    }

    /// world position of a marker in the initial configuration (m)
    pub fn initial_position(&self, id: MarkerId) -> Vector3<f64> {
        self.initial_pose(id).0
    }

    /// world rotation (marker axes → world) of a marker in the initial configuration
    pub fn initial_rotation(&self, id: MarkerId) -> Matrix3<f64> {
        self.initial_pose(id).1
    }

    /// world position (m) and rotation of a marker in the initial configuration
    fn initial_pose(&self, id: MarkerId) -> (Vector3<f64>, Matrix3<f64>) {
        let list = self.markers.expect("markers").borrow();
        let m = &list[id];
        let pose = match m.owner {
            Owner::Frame(f) => &self.frame_poses[f],
            Owner::Body(b) => &self.body_poses[b],
        };
        (pose.r + pose.rot * m.position, pose.rot * m.rot)
    }

    /// distance between two markers in the initial configuration (m)
    pub fn initial_distance(&self, a: MarkerId, b: MarkerId) -> Result<f64> {
        Ok((self.initial_position(b) - self.initial_position(a)).norm())
    }
}

pub(crate) fn kind_word(k: Kind) -> &'static str {
    match k {
        Kind::Frame => "frame",
        Kind::Body => "body",
        Kind::Joint => "joint",
        Kind::Force => "force element",
    }
}
