//! embers-plugin-sdk: write a force element for embers outside the embers source tree.
//!
//! Implement [`ForceElement`] as in-tree code does, write a builder
//! `fn(&PluginParams) -> Result<Box<dyn ForceElement>, String>`, and export the types from a
//! `cdylib` crate with one macro call:
//!
//! ```
//! use embers_plugin_sdk::{Energy, ForceElement, ForceInput, ForceOutput, MarkerId, ParamDoc, PluginParams};
//!
//! /// a linear damper along the line between two markers (N·s/m)
//! struct MyDamper { markers: [MarkerId; 2], c: f64 }
//!
//! impl ForceElement for MyDamper {
//!     fn type_name(&self) -> &'static str { "my_damper" }
//!     fn markers(&self) -> &[MarkerId] { &self.markers }
//!     fn compute(&self, inp: &ForceInput, out: &mut ForceOutput) -> Energy {
//!         let (a, b) = (&inp.markers[0], &inp.markers[1]);
//!         let d = b.p - a.p;
//!         let e = d / d.norm();
//!         let rate = e.dot(&(b.v - a.v));
//!         let f = self.c * rate; // N, tension positive
//!         out.wrenches[1].force -= f * e;
//!         out.wrenches[0].force += f * e;
//!         out.wrenches[0].torque += d.cross(&(f * e));
//!         Energy { potential: 0.0, dissipated: f * rate, external: 0.0 }
//!     }
//! }
//!
//! fn build_my_damper(p: &PluginParams) -> Result<Box<dyn ForceElement>, String> {
//!     let c = p.json.get("damping").and_then(|v| v.as_f64()).ok_or("`damping` (N·s/m) required")?;
//!     Ok(Box::new(MyDamper { markers: [p.marker("from")?, p.marker("to")?], c }))
//! }
//!
//! embers_plugin_sdk::export_plugin![
//!     embers_plugin_sdk::PluginType {
//!         name: "my_damper",
//!         description: "linear damper along the line between two markers",
//!         params: &[
//!             ParamDoc { name: "from", unit: "", doc: "first marker", default: None },
//!             ParamDoc { name: "to", unit: "", doc: "second marker", default: None },
//!             ParamDoc { name: "damping", unit: "N·s/m", doc: "damping rate", default: None },
//!         ],
//!         marker_keys: &["from", "to"],
//!         build: build_my_damper,
//!     },
//! ];
//! # assert_eq!(embers_plugin_types()[0].name, "my_damper");
//! ```
//!
//! The macro exports `embers_plugin_entry` (ABI version
//! [`embers_framework::plugin::abi::ABI_VERSION`]); every call from the host runs inside
//! `catch_unwind`, so a panic in the element becomes an error message in the host. The host
//! resolves the parameters named in `marker_keys` to markers; the builder sees them as
//! element-local indices `0, 1, …` through [`PluginParams::marker`]. Guide: docs/plugins.md.

pub use embers_framework::body::MassProperties;
pub use embers_framework::force::spring_damper::SpringDamper;
pub use embers_framework::force::{
    Energy, ForceElement, ForceInput, ForceJacobian, ForceOutput, MarkerId, MarkerState, Wrench,
};
pub use embers_framework::math;
pub use embers_framework::model::registry::ParamDoc;
pub use embers_framework::plugin::abi;
pub use embers_framework::plugin::PluginParams;

use abi::{
    CElementInfo, CEnergy, CMarker, CMassProperties, CWrench, ErrorOut, PluginDecl, TypeDecl,
    STATUS_ERROR, STATUS_OK,
};
use std::ffi::{c_char, c_void, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// One exported type.
pub struct PluginType {
    pub name: &'static str,
    pub description: &'static str,
    pub params: &'static [ParamDoc],
    /// parameter keys naming markers, in the element's marker order
    pub marker_keys: &'static [&'static str],
    pub build: fn(&PluginParams) -> Result<Box<dyn ForceElement>, String>,
}

/// One exported body type: a rigid body whose mass properties the plugin computes from its
/// parameters (kg, m, kg·m² about the centre of mass in body axes).
pub struct PluginBody {
    pub name: &'static str,
    pub description: &'static str,
    pub params: &'static [ParamDoc],
    pub build: fn(&PluginParams) -> Result<MassProperties, String>,
}

/// An element behind a handle, with what the host asks about it.
struct ForceHandle {
    element: Box<dyn ForceElement>,
    channel_names: Vec<String>,
    inputs: Vec<MarkerState>,
    wrenches: Vec<Wrench>,
}

impl ForceHandle {
    /// copy the host's marker states into the element's input buffer
    fn load_inputs(&mut self, ms: &[CMarker]) -> Result<(), String> {
        if ms.len() != self.inputs.len() {
            return Err(format!(
                "{} markers given, the element has {}",
                ms.len(),
                self.inputs.len()
            ));
        }
        for (dst, m) in self.inputs.iter_mut().zip(ms) {
            dst.p = m.p.into();
            dst.rot = math::Matrix3::from_row_slice(&m.rot);
            dst.v = m.v.into();
            dst.w = m.w.into();
        }
        Ok(())
    }
}

/// What a handle points to.
enum Handle {
    Force(ForceHandle),
    Body(MassProperties),
}

/// the force element behind a handle
///
/// # Safety
/// `h` came from [`create`].
unsafe fn force_handle<'a>(h: *const c_void) -> Result<&'a mut ForceHandle, String> {
    match &mut *(h as *mut Handle) {
        Handle::Force(f) => Ok(f),
        Handle::Body(_) => Err("a body handle was used as a force element".into()),
    }
}

/// Owned C strings and tables behind the static declaration.
pub struct Declaration {
    _strings: Vec<CString>,
    _types: Vec<TypeDecl>,
    decl: PluginDecl,
}

// SAFETY: immutable after construction; the pointers refer to the owned fields
unsafe impl Send for Declaration {}
unsafe impl Sync for Declaration {}

impl Declaration {
    /// the declaration the entry symbol returns
    pub fn as_ptr(&self) -> *const PluginDecl {
        &self.decl
    }
}

fn panic_message(p: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        format!("panic: {s}")
    } else if let Some(s) = p.downcast_ref::<String>() {
        format!("panic: {s}")
    } else {
        "panic".into()
    }
}

/// Build the declaration of `types` with the given function table (used by [`export_plugin!`]).
#[allow(clippy::too_many_arguments)]
pub fn declaration(
    types: &'static [PluginType],
    bodies: &'static [PluginBody],
    create: abi::CreateFn,
    describe: abi::DescribeFn,
    channel_name: abi::ChannelNameFn,
    initial_states: abi::InitialStatesFn,
    evaluate: abi::EvaluateFn,
    jacobian: abi::JacobianFn,
    body_mass_properties: abi::BodyMassFn,
    destroy: abi::DestroyFn,
) -> Declaration {
    let mut strings = Vec::new();
    let mut cs = |s: String| -> *const c_char {
        let c = CString::new(s.replace('\0', " ")).expect("no NUL");
        let p = c.as_ptr();
        strings.push(c);
        p
    };
    let version = cs(embers_framework_version().to_string());
    let params_json = |params: &[ParamDoc]| {
        let v: Vec<serde_json::Value> = params.iter().map(|p| serde_json::json!({"name": p.name, "unit": p.unit, "doc": p.doc, "default": p.default})).collect();
        serde_json::to_string(&v).expect("json")
    };
    let mut tds = Vec::new();
    for t in types {
        tds.push(TypeDecl {
            kind: abi::KIND_FORCE,
            name: cs(t.name.into()),
            description: cs(t.description.into()),
            params_json: cs(params_json(t.params)),
            marker_keys_json: cs(serde_json::to_string(t.marker_keys).expect("json")),
        });
    }
    for b in bodies {
        tds.push(TypeDecl {
            kind: abi::KIND_BODY,
            name: cs(b.name.into()),
            description: cs(b.description.into()),
            params_json: cs(params_json(b.params)),
            marker_keys_json: cs("[]".into()),
        });
    }
    let decl = PluginDecl {
        abi_version: abi::ABI_VERSION,
        embers_version: version,
        n_types: tds.len(),
        types: tds.as_ptr(),
        create,
        describe,
        channel_name,
        initial_states,
        evaluate,
        jacobian,
        body_mass_properties,
        destroy,
    };
    Declaration {
        _strings: strings,
        _types: tds,
        decl,
    }
}

fn embers_framework_version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

/// # Safety
/// ABI contract: `params` holds `len` bytes; `out` and `err` are valid.
pub unsafe fn create(
    types: &'static [PluginType],
    bodies: &'static [PluginBody],
    index: usize,
    params: *const u8,
    len: usize,
    out: *mut *mut c_void,
    err: *mut ErrorOut,
) -> i32 {
    let r = catch_unwind(AssertUnwindSafe(|| -> Result<*mut c_void, String> {
        let bytes = std::slice::from_raw_parts(params, len);
        let json: serde_json::Value =
            serde_json::from_slice(bytes).map_err(|e| format!("parameters: {e}"))?;
        let h = if index < types.len() {
            let t = &types[index];
            let element = (t.build)(&PluginParams {
                json: &json,
                marker_keys: t.marker_keys,
            })?;
            let n = element.markers().len();
            let channel_names = element.channel_names();
            Handle::Force(ForceHandle {
                element,
                channel_names,
                inputs: vec![MarkerState::default(); n],
                wrenches: vec![Wrench::default(); n],
            })
        } else {
            let b = bodies
                .get(index - types.len())
                .ok_or_else(|| format!("no type with index {index}"))?;
            Handle::Body((b.build)(&PluginParams {
                json: &json,
                marker_keys: &[],
            })?)
        };
        Ok(Box::into_raw(Box::new(h)) as *mut c_void)
    }));
    match r {
        Ok(Ok(h)) => {
            *out = h;
            STATUS_OK
        }
        Ok(Err(m)) => {
            abi::write_error(err, &m);
            STATUS_ERROR
        }
        Err(p) => {
            abi::write_error(err, &panic_message(p));
            STATUS_ERROR
        }
    }
}

/// # Safety
/// `h` came from [`create`].
pub unsafe fn describe(h: *const c_void, out: *mut CElementInfo) -> i32 {
    let r = catch_unwind(AssertUnwindSafe(|| -> Result<CElementInfo, String> {
        let h = force_handle(h)?;
        Ok(CElementInfo {
            n_states: h.element.n_states(),
            n_channels: h.channel_names.len(),
            is_stiff: h.element.is_stiff() as u8,
            independent_markers: h.element.independent_markers() as u8,
            has_jacobian: h.element.has_jacobian() as u8,
        })
    }));
    match r {
        Ok(Ok(i)) => {
            *out = i;
            STATUS_OK
        }
        _ => STATUS_ERROR,
    }
}

/// # Safety
/// `h` came from [`create`]; `out` is valid.
pub unsafe fn body_mass_properties(h: *const c_void, out: *mut CMassProperties) -> i32 {
    match &*(h as *const Handle) {
        Handle::Body(p) => {
            *out = CMassProperties {
                mass: p.mass,
                com: [p.com.x, p.com.y, p.com.z],
                inertia: abi::row_major(&p.inertia),
            };
            STATUS_OK
        }
        Handle::Force(_) => STATUS_ERROR,
    }
}

/// # Safety
/// `h` came from [`create`]; `out` is a valid buffer.
pub unsafe fn channel_name(h: *const c_void, index: usize, out: *mut ErrorOut) -> i32 {
    let Ok(h) = force_handle(h) else {
        return STATUS_ERROR;
    };
    match h.channel_names.get(index) {
        Some(n) => {
            abi::write_error(out, n);
            STATUS_OK
        }
        None => STATUS_ERROR,
    }
}

/// # Safety
/// `h` came from [`create`]; `z` holds `n` values.
pub unsafe fn initial_states(h: *const c_void, z: *mut f64, n: usize) -> i32 {
    let r = catch_unwind(AssertUnwindSafe(|| -> Result<(), String> {
        let h = force_handle(h)?;
        h.element
            .initial_states(std::slice::from_raw_parts_mut(z, n));
        Ok(())
    }));
    if matches!(r, Ok(Ok(()))) {
        STATUS_OK
    } else {
        STATUS_ERROR
    }
}

/// # Safety
/// ABI contract: every pointer is valid for the length passed with it; the host calls one
/// handle from one thread at a time.
#[allow(clippy::too_many_arguments)]
pub unsafe fn evaluate(
    h: *const c_void,
    t: f64,
    markers: *const CMarker,
    n_markers: usize,
    z: *const f64,
    n_z: usize,
    wrenches: *mut CWrench,
    z_dot: *mut f64,
    channels: *mut f64,
    n_channels: usize,
    energy: *mut CEnergy,
    err: *mut ErrorOut,
) -> i32 {
    let r = catch_unwind(AssertUnwindSafe(|| -> Result<(), String> {
        let h = force_handle(h)?;
        h.load_inputs(std::slice::from_raw_parts(markers, n_markers))?;
        for w in h.wrenches.iter_mut() {
            *w = Wrench::default();
        }
        let zs = if n_z == 0 {
            &[][..]
        } else {
            std::slice::from_raw_parts(z, n_z)
        };
        let zd = if n_z == 0 {
            &mut [][..]
        } else {
            std::slice::from_raw_parts_mut(z_dot, n_z)
        };
        let ch = if n_channels == 0 {
            &mut [][..]
        } else {
            std::slice::from_raw_parts_mut(channels, n_channels)
        };
        let input = ForceInput {
            t,
            markers: &h.inputs,
            z: zs,
            record: true,
        };
        let mut output = ForceOutput {
            wrenches: &mut h.wrenches,
            z_dot: zd,
            channels: ch,
        };
        let e = h.element.compute_checked(&input, &mut output)?;
        let out = std::slice::from_raw_parts_mut(wrenches, n_markers);
        for (o, w) in out.iter_mut().zip(&h.wrenches) {
            o.force = [w.force.x, w.force.y, w.force.z];
            o.torque = [w.torque.x, w.torque.y, w.torque.z];
        }
        *energy = CEnergy {
            potential: e.potential,
            dissipated: e.dissipated,
            external: e.external,
        };
        Ok(())
    }));
    match r {
        Ok(Ok(())) => STATUS_OK,
        Ok(Err(m)) => {
            abi::write_error(err, &m);
            STATUS_ERROR
        }
        Err(p) => {
            abi::write_error(err, &panic_message(p));
            STATUS_ERROR
        }
    }
}

/// # Safety
/// ABI contract: `markers` holds `n_markers` values, `blocks` `n_markers² · 72`.
pub unsafe fn jacobian(
    h: *const c_void,
    t: f64,
    markers: *const CMarker,
    n_markers: usize,
    blocks: *mut f64,
    err: *mut ErrorOut,
) -> i32 {
    let r = catch_unwind(AssertUnwindSafe(|| -> Result<(), String> {
        let h = force_handle(h)?;
        h.load_inputs(std::slice::from_raw_parts(markers, n_markers))?;
        let mut b = vec![[[0.0f64; 12]; 6]; n_markers * n_markers];
        h.element.jacobian(
            &ForceInput {
                t,
                markers: &h.inputs,
                z: &[],
                record: false,
            },
            &mut ForceJacobian { blocks: &mut b },
        );
        let out = std::slice::from_raw_parts_mut(blocks, n_markers * n_markers * 72);
        for (k, blk) in b.iter().enumerate() {
            for r in 0..6 {
                out[k * 72 + r * 12..k * 72 + r * 12 + 12].copy_from_slice(&blk[r]);
            }
        }
        Ok(())
    }));
    match r {
        Ok(Ok(())) => STATUS_OK,
        Ok(Err(m)) => {
            abi::write_error(err, &m);
            STATUS_ERROR
        }
        Err(p) => {
            abi::write_error(err, &panic_message(p));
            STATUS_ERROR
        }
    }
}

/// # Safety
/// `h` came from [`create`] and is not used afterwards.
pub unsafe fn destroy(h: *mut c_void) {
    if !h.is_null() {
        let _ = catch_unwind(AssertUnwindSafe(|| drop(Box::from_raw(h as *mut Handle))));
    }
}

/// Export plugin types from a `cdylib` crate: defines the entry symbol `embers_plugin_entry`.
#[macro_export]
macro_rules! export_plugin {
    (forces: [$($t:expr),* $(,)?], bodies: [$($b:expr),* $(,)?] $(,)?) => {
        $crate::export_plugin!(@impl [$($t),*] [$($b),*]);
    };
    ($($t:expr),+ $(,)?) => {
        $crate::export_plugin!(@impl [$($t),+] []);
    };
    (@impl [$($t:expr),*] [$($b:expr),*]) => {
        static EMBERS_PLUGIN_TYPES: &[$crate::PluginType] = &[$($t),*];
        static EMBERS_PLUGIN_BODIES: &[$crate::PluginBody] = &[$($b),*];

        unsafe extern "C" fn embers_plugin_create(i: usize, p: *const u8, n: usize, out: *mut *mut ::std::ffi::c_void, err: *mut $crate::abi::ErrorOut) -> i32 {
            unsafe { $crate::create(EMBERS_PLUGIN_TYPES, EMBERS_PLUGIN_BODIES, i, p, n, out, err) }
        }
        unsafe extern "C" fn embers_plugin_body_mass_properties(h: *const ::std::ffi::c_void, out: *mut $crate::abi::CMassProperties) -> i32 {
            unsafe { $crate::body_mass_properties(h, out) }
        }
        unsafe extern "C" fn embers_plugin_describe(h: *const ::std::ffi::c_void, out: *mut $crate::abi::CElementInfo) -> i32 {
            unsafe { $crate::describe(h, out) }
        }
        unsafe extern "C" fn embers_plugin_channel_name(h: *const ::std::ffi::c_void, i: usize, out: *mut $crate::abi::ErrorOut) -> i32 {
            unsafe { $crate::channel_name(h, i, out) }
        }
        unsafe extern "C" fn embers_plugin_initial_states(h: *const ::std::ffi::c_void, z: *mut f64, n: usize) -> i32 {
            unsafe { $crate::initial_states(h, z, n) }
        }
        #[allow(clippy::too_many_arguments)]
        unsafe extern "C" fn embers_plugin_evaluate(
            h: *const ::std::ffi::c_void, t: f64, m: *const $crate::abi::CMarker, nm: usize, z: *const f64, nz: usize,
            w: *mut $crate::abi::CWrench, zd: *mut f64, c: *mut f64, nc: usize, e: *mut $crate::abi::CEnergy, err: *mut $crate::abi::ErrorOut,
        ) -> i32 {
            unsafe { $crate::evaluate(h, t, m, nm, z, nz, w, zd, c, nc, e, err) }
        }
        unsafe extern "C" fn embers_plugin_jacobian(h: *const ::std::ffi::c_void, t: f64, m: *const $crate::abi::CMarker, nm: usize, b: *mut f64, err: *mut $crate::abi::ErrorOut) -> i32 {
            unsafe { $crate::jacobian(h, t, m, nm, b, err) }
        }
        unsafe extern "C" fn embers_plugin_destroy(h: *mut ::std::ffi::c_void) {
            unsafe { $crate::destroy(h) }
        }

        /// the plugin's declaration (entry point of the embers plugin ABI)
        #[unsafe(no_mangle)]
        pub extern "C" fn embers_plugin_entry() -> *const $crate::abi::PluginDecl {
            static DECL: ::std::sync::OnceLock<$crate::Declaration> = ::std::sync::OnceLock::new();
            DECL.get_or_init(|| {
                $crate::declaration(
                    EMBERS_PLUGIN_TYPES,
                    EMBERS_PLUGIN_BODIES,
                    embers_plugin_create,
                    embers_plugin_describe,
                    embers_plugin_channel_name,
                    embers_plugin_initial_states,
                    embers_plugin_evaluate,
                    embers_plugin_jacobian,
                    embers_plugin_body_mass_properties,
                    embers_plugin_destroy,
                )
            })
            .as_ptr()
        }

        /// the same force-element types for linking in-process (tests, static builds)
        pub fn embers_plugin_types() -> &'static [$crate::PluginType] {
            EMBERS_PLUGIN_TYPES
        }

        /// the same body types for linking in-process
        pub fn embers_plugin_bodies() -> &'static [$crate::PluginBody] {
            EMBERS_PLUGIN_BODIES
        }
    };
}
