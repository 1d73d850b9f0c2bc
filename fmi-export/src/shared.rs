//! Data a model reads but never changes — its maps, a drive cycle, a DP policy — held once and
//! shared, and kept out of serialized FMU states.
//!
//! A [`Shared`] value is an `Arc` with a fingerprint of its content. A snapshot
//! (fmi2GetFMUstate) copies the `Arc`, not the data; a serialized state (fmi2SerializeFMUstate)
//! holds only the fingerprint. Deserializing finds the data again by its fingerprint among the
//! values this process holds: an instance of the FMU initialized with the same tables and
//! files. Without one the state is refused, naming what it needs: the data it would need is
//! not in it, by design (a 60 MB DP policy in every state was the alternative).

use serde::de::{self, DeserializeOwned, Deserializer};
use serde::ser::{self, Serializer};
use serde::{Deserialize, Serialize};
use std::any::Any;
use std::collections::HashMap;
use std::hash::Hasher;
use std::sync::{Arc, Mutex, OnceLock, Weak};

/// Read-only data of type `T`, shared between instances, snapshots and states.
pub struct Shared<T> {
    value: Arc<T>,
    fingerprint: u64,
}

type Registry = Mutex<HashMap<u64, Weak<dyn Any + Send + Sync>>>;

thread_local! {
    /// Why the last deserialization on this thread could not find its shared data: serde
    /// formats such as postcard keep no message of their own.
    static MISSING: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
}

/// Why the last deserialization on this thread failed to find shared data, if it did; taken.
pub fn take_missing() -> Option<String> {
    MISSING.with(|m| m.borrow_mut().take())
}

/// Every shared value this process holds, by fingerprint; dead ones are dropped as new ones
/// come.
fn registry() -> &'static Registry {
    static REGISTRY: OnceLock<Registry> = OnceLock::new();
    REGISTRY.get_or_init(Default::default)
}

/// A hasher that takes bytes as postcard writes them.
struct Fingerprint(std::collections::hash_map::DefaultHasher);

impl postcard::ser_flavors::Flavor for Fingerprint {
    type Output = u64;

    fn try_push(&mut self, data: u8) -> postcard::Result<()> {
        self.0.write_u8(data);
        Ok(())
    }

    fn try_extend(&mut self, data: &[u8]) -> postcard::Result<()> {
        self.0.write(data);
        Ok(())
    }

    fn finalize(self) -> postcard::Result<u64> {
        Ok(self.0.finish())
    }
}

impl<T: Serialize + Send + Sync + 'static> Shared<T> {
    /// Shares `value`, fingerprinted by its content (the same content anywhere in the process
    /// gets the same fingerprint, so a state finds it again).
    pub fn new(value: T) -> Shared<T> {
        // DefaultHasher::new has fixed keys: a fingerprint is the same in every process.
        let flavor = Fingerprint(std::collections::hash_map::DefaultHasher::new());
        let hash = postcard::serialize_with_flavor(&value, flavor).unwrap_or(0);
        // The type is part of the fingerprint: equal bytes of two types are two values.
        let mut h = std::collections::hash_map::DefaultHasher::new();
        h.write_u64(hash);
        h.write(std::any::type_name::<T>().as_bytes());
        let fingerprint = h.finish();
        let mut known = registry().lock().unwrap_or_else(|p| p.into_inner());
        known.retain(|_, w| w.strong_count() > 0);
        // The same content already held (another instance read the same file) is shared, not
        // held twice: one DP policy for every instance that replays it.
        if let Some(held) = known
            .get(&fingerprint)
            .and_then(Weak::upgrade)
            .and_then(|a| a.downcast::<T>().ok())
        {
            return Shared {
                value: held,
                fingerprint,
            };
        }
        let value = Arc::new(value);
        let any: Arc<dyn Any + Send + Sync> = value.clone();
        known.insert(fingerprint, Arc::downgrade(&any));
        Shared { value, fingerprint }
    }
}

impl<T: Serialize + Send + Sync + 'static> From<T> for Shared<T> {
    fn from(value: T) -> Self {
        Shared::new(value)
    }
}

impl<T> std::ops::Deref for Shared<T> {
    type Target = T;

    #[inline]
    fn deref(&self) -> &T {
        &self.value
    }
}

impl<T> Clone for Shared<T> {
    fn clone(&self) -> Self {
        Shared {
            value: self.value.clone(),
            fingerprint: self.fingerprint,
        }
    }
}

impl<T> PartialEq for Shared<T> {
    fn eq(&self, other: &Self) -> bool {
        self.fingerprint == other.fingerprint
    }
}

impl<T: std::fmt::Debug> std::fmt::Debug for Shared<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.value.fmt(f)
    }
}

/// The serialized form: the fingerprint alone.
impl<T> Serialize for Shared<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.fingerprint == 0 {
            return Err(ser::Error::custom("shared data without a fingerprint"));
        }
        s.serialize_u64(self.fingerprint)
    }
}

impl<'de, T: DeserializeOwned + Send + Sync + 'static> Deserialize<'de> for Shared<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let fingerprint = u64::deserialize(d)?;
        let known = registry().lock().unwrap_or_else(|p| p.into_inner());
        let value = known
            .get(&fingerprint)
            .and_then(Weak::upgrade)
            .and_then(|a| a.downcast::<T>().ok())
            .ok_or_else(|| {
                let why = format!(
                    "the state needs read-only data (a {}, fingerprint {fingerprint:016x}) that no instance in this process holds: restore it into an instance initialized with the same parameters and files",
                    std::any::type_name::<T>().rsplit("::").next().unwrap_or("table")
                );
                MISSING.with(|m| *m.borrow_mut() = Some(why.clone()));
                de::Error::custom(why)
            })?;
        Ok(Shared { value, fingerprint })
    }
}

/// A file's contents loaded once per instance and kept while the names or paths it was loaded
/// by stay: a unit's default tables read at instantiation, a table a user names read at the
/// initialization that names it, and the default read again (never the user's kept) when a
/// later initialization names the default again. The master repeats an FMU's initialization
/// (its inputs set again while it propagates them), so a day-long route or a DP policy is not
/// read again each time. The key is in the FMU state with the data's fingerprint.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(bound(
    serialize = "",
    deserialize = "T: DeserializeOwned + Send + Sync + 'static"
))]
pub struct Kept<T>(Option<(String, Shared<T>)>);

impl<T> Default for Kept<T> {
    fn default() -> Self {
        Kept(None)
    }
}

impl<T: Serialize + Send + Sync + 'static> Kept<T> {
    /// What `key` names: kept, or loaded by `load` (the old contents dropped first); whether it
    /// was loaded now is the second value.
    pub fn get(
        &mut self,
        key: &str,
        load: impl FnOnce() -> Result<T, String>,
    ) -> Result<(Shared<T>, bool), String> {
        match &self.0 {
            Some((k, v)) if k == key => return Ok((v.clone(), false)),
            _ => self.0 = None,
        }
        let v = Shared::new(load()?);
        self.0 = Some((key.to_owned(), v.clone()));
        Ok((v, true))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kept_data_follows_its_key_back_to_the_default() {
        let mut kept = Kept::default();
        let (a, loaded) = kept.get("default.csv", || Ok(vec![1.0f64])).unwrap();
        assert!(loaded && a[0] == 1.0);
        let (b, loaded) = kept.get("mine.csv", || Ok(vec![2.0])).unwrap();
        assert!(loaded && b[0] == 2.0);
        let (_, loaded) = kept.get("mine.csv", || Err("read twice".into())).unwrap();
        assert!(!loaded);
        // Back to the default name: the default's contents, not the user's kept ones.
        let (c, loaded) = kept.get("default.csv", || Ok(vec![1.0])).unwrap();
        assert!(loaded && c[0] == 1.0);
        let e = kept
            .get("gone.csv", || Err("no such file".into()))
            .unwrap_err();
        assert_eq!(e, "no such file");
    }

    #[test]
    fn a_shared_value_serializes_as_its_fingerprint_and_comes_back_while_it_lives() {
        let table = Shared::new(vec![1.5f64; 10_000]);
        let bytes = postcard::to_allocvec(&table).unwrap();
        assert!(bytes.len() <= 10, "{} bytes", bytes.len());
        let back: Shared<Vec<f64>> = postcard::from_bytes(&bytes).unwrap();
        assert!(
            Arc::ptr_eq(&back.value, &table.value),
            "the same data, not a copy"
        );
        // Another type with the same bytes is another value.
        let other: Result<Shared<Vec<u8>>, _> = postcard::from_bytes(&bytes);
        assert!(other.is_err());
        // The same content made again is the one already held.
        let again = Shared::new(vec![1.5f64; 10_000]);
        assert!(Arc::ptr_eq(&again.value, &table.value));
        drop(again);
        drop((table, back));
        let gone: Result<Shared<Vec<f64>>, _> = postcard::from_bytes(&bytes);
        assert!(gone.is_err());
        assert!(take_missing()
            .unwrap()
            .contains("no instance in this process"));
    }
}
