//! The FMU-state functions: get, set and free a snapshot, and its serialized form (a tag,
//! the GUID, then postcard), refused unless the model and its clock check out.

use super::{enter, slice, slice_mut};
use crate::abi::*;
use crate::catalog::Catalog;
use crate::instance::Snapshot;
use crate::model::FmuModel;
use crate::state::Call;
use std::ptr::null_mut;

/// `fmi2GetFMUstate` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn get_fmu_state<M: FmuModel>(c: Component, state: *mut FmuState) -> Status {
    unsafe {
        enter::<M>(c, Call::FmuState("fmi2GetFMUstate"), |inst| {
            if state.is_null() {
                return inst.fail("fmi2GetFMUstate: FMUstate is NULL");
            }
            let snap = inst.snapshot();
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snap)) as FmuState;
            } else {
                // The importer hands back a state we made earlier: overwrite it in place.
                *(*state as *mut Snapshot<M>) = snap;
            }
            OK
        })
    }
}

/// `fmi2SetFMUstate` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn set_fmu_state<M: FmuModel>(c: Component, state: FmuState) -> Status {
    unsafe {
        enter::<M>(c, Call::FmuState("fmi2SetFMUstate"), |inst| {
            if state.is_null() {
                return inst.fail("fmi2SetFMUstate: FMUstate is NULL");
            }
            let snap = &*(state as *const Snapshot<M>);
            inst.model = snap.model.clone();
            inst.clock = snap.clock;
            inst.state = snap.state;
            inst.init_dirty = snap.init_dirty;
            OK
        })
    }
}

/// `fmi2FreeFMUstate` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn free_fmu_state<M: FmuModel>(c: Component, state: *mut FmuState) -> Status {
    unsafe {
        enter::<M>(c, Call::FmuState("fmi2FreeFMUstate"), |_| {
            if !state.is_null() && !(*state).is_null() {
                drop(Box::from_raw(*state as *mut Snapshot<M>));
                *state = null_mut();
            }
            OK
        })
    }
}

/// Serialized states start with this tag and the FMU's GUID, so a state from another FMU or
/// another build is refused instead of misread.
/// (2: the snapshot holds whether values set in Initialization Mode are pending.)
pub(crate) const STATE_TAG: &[u8] = b"hevesim-fmu-state-2\0";

fn serialize<M: FmuModel>(catalog: &Catalog<M>, snap: &Snapshot<M>) -> Result<Vec<u8>, String> {
    let mut bytes = STATE_TAG.to_vec();
    bytes.extend_from_slice(catalog.guid.as_bytes());
    postcard::to_extend(snap, bytes).map_err(|e| format!("cannot serialize the FMU state: {e}"))
}

/// `fmi2SerializedFMUstateSize` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn serialized_fmu_state_size<M: FmuModel>(
    c: Component,
    state: FmuState,
    size: *mut usize,
) -> Status {
    unsafe {
        enter::<M>(c, Call::FmuState("fmi2SerializedFMUstateSize"), |inst| {
            if state.is_null() || size.is_null() {
                return inst.fail("fmi2SerializedFMUstateSize: FMUstate or size is NULL");
            }
            match serialize(inst.catalog, &*(state as *const Snapshot<M>)) {
                Ok(b) => {
                    *size = b.len();
                    OK
                }
                Err(why) => inst.fail(&why),
            }
        })
    }
}

/// `fmi2SerializeFMUstate` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn serialize_fmu_state<M: FmuModel>(
    c: Component,
    state: FmuState,
    bytes: *mut Byte,
    size: usize,
) -> Status {
    unsafe {
        enter::<M>(c, Call::FmuState("fmi2SerializeFMUstate"), |inst| {
            if state.is_null() {
                return inst.fail("fmi2SerializeFMUstate: FMUstate is NULL");
            }
            let run = || -> Result<(), String> {
                let data = serialize(inst.catalog, &*(state as *const Snapshot<M>))?;
                if size < data.len() {
                    return Err(format!(
                        "buffer of {size} bytes is smaller than the state ({} bytes)",
                        data.len()
                    ));
                }
                let out = slice_mut(bytes as *mut u8, data.len(), "serializedState")?;
                out.copy_from_slice(&data);
                Ok(())
            };
            match run() {
                Ok(()) => OK,
                Err(why) => inst.fail(&format!("fmi2SerializeFMUstate: {why}")),
            }
        })
    }
}

/// `fmi2DeSerializeFMUstate` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn deserialize_fmu_state<M: FmuModel>(
    c: Component,
    bytes: *const Byte,
    size: usize,
    state: *mut FmuState,
) -> Status {
    unsafe {
        enter::<M>(c, Call::FmuState("fmi2DeSerializeFMUstate"), |inst| {
            let run = || -> Result<Snapshot<M>, String> {
                if state.is_null() {
                    return Err("FMUstate is NULL".into());
                }
                let data = slice(bytes as *const u8, size, "serializedState")?;
                let header_len = STATE_TAG.len() + inst.catalog.guid.len();
                if data.len() < header_len || &data[..STATE_TAG.len()] != STATE_TAG {
                    return Err("the bytes are not a serialized state of this FMU".into());
                }
                if &data[STATE_TAG.len()..header_len] != inst.catalog.guid.as_bytes() {
                    return Err("the state was serialized by an FMU with another GUID".into());
                }
                crate::shared::take_missing();
                let snap: Snapshot<M> = postcard::from_bytes(&data[header_len..]).map_err(|e| {
                    crate::shared::take_missing()
                        .unwrap_or_else(|| format!("corrupt serialized state: {e}"))
                })?;
                snap.clock
                    .check()
                    .map_err(|why| format!("corrupt serialized state: {why}"))?;
                snap.model
                    .check_state()
                    .map_err(|why| format!("corrupt serialized state: {why}"))?;
                Ok(snap)
            };
            match run() {
                Ok(snap) => {
                    if (*state).is_null() {
                        *state = Box::into_raw(Box::new(snap)) as FmuState;
                    } else {
                        *(*state as *mut Snapshot<M>) = snap;
                    }
                    OK
                }
                Err(why) => inst.fail(&format!("fmi2DeSerializeFMUstate: {why}")),
            }
        })
    }
}
