//! pythonize's deserializer, without its dataclass probe on plain dicts and lists.
//!
//! Before reading a struct, pythonize asks the object for `__dataclass_fields__`; on the stable
//! ABI a missing attribute is an AttributeError raised, formatted and cleared, ≈ 1 µs, for every
//! struct of a scenario (every robot dict, every nested section): most of the time a small
//! scenario takes to read, which is what a batch of many small scenarios pays. [`Depy`] walks
//! dicts, lists and tuples itself and hands everything else (numbers, strings, enums,
//! dataclasses, other mappings and sequences) to pythonize, so values and error messages are
//! pythonize's own.
//!
//! numpy values are read as the Python values they stand for: a numpy scalar (`np.float32(0.1)`,
//! `np.int64(3)`, `np.bool_`) or array where a number or a list is expected goes through its
//! `tolist()` first (pythonize knows only Python's own number types, and would refuse them).

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use pythonize::{Depythonizer, PythonizeError};
use serde::de::{self, DeserializeSeed, MapAccess, SeqAccess, Visitor};

/// A Python object to deserialize.
pub struct Depy<'py>(pub Bound<'py, PyAny>);

type Result<T> = std::result::Result<T, PythonizeError>;

/// `obj`, or for a numpy scalar or array the plain Python value it holds (`tolist()`). Python's
/// own types are passed through without a look at their type's module (the common case, once
/// per value of a scenario).
fn plain(obj: Bound<'_, PyAny>) -> Result<Bound<'_, PyAny>> {
    if obj.is_instance_of::<PyFloat>()
        || obj.is_instance_of::<PyInt>()
        || obj.is_instance_of::<PyDict>()
        || obj.is_instance_of::<PyList>()
        || obj.is_instance_of::<PyString>()
        || obj.is_instance_of::<PyTuple>()
        || obj.is_instance_of::<PyBool>()
        || obj.is_none()
    {
        return Ok(obj);
    }
    let numpy = obj
        .get_type()
        .module()
        .is_ok_and(|m| m.to_str().is_ok_and(|m| m == "numpy"));
    if numpy && obj.hasattr("tolist")? {
        return Ok(obj.call_method0("tolist")?);
    }
    Ok(obj)
}

macro_rules! forward {
    ($($method:ident),* $(,)?) => {$(
        fn $method<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
            (&mut Depythonizer::from_object(&self.0)).$method(visitor)
        }
    )*};
}

impl Depy<'_> {
    fn is_list_or_tuple(&self) -> bool {
        self.0.is_instance_of::<PyList>() || self.0.is_instance_of::<PyTuple>()
    }
}

impl<'de, 'py> de::Deserializer<'de> for Depy<'py> {
    type Error = PythonizeError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        if let Ok(d) = self.0.cast::<PyDict>() {
            visitor.visit_map(Dict::new(d))
        } else if self.is_list_or_tuple() {
            visitor.visit_seq(Seq::new(&self.0)?)
        } else {
            (&mut Depythonizer::from_object(&self.0)).deserialize_any(visitor)
        }
    }

    fn deserialize_map<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        match self.0.cast::<PyDict>() {
            Ok(d) => visitor.visit_map(Dict::new(d)),
            Err(_) => (&mut Depythonizer::from_object(&self.0)).deserialize_map(visitor),
        }
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value> {
        match self.0.cast::<PyDict>() {
            Ok(d) => visitor.visit_map(Dict::new(d)),
            Err(_) => {
                (&mut Depythonizer::from_object(&self.0)).deserialize_struct(name, fields, visitor)
            }
        }
    }

    fn deserialize_seq<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        if self.is_list_or_tuple() {
            visitor.visit_seq(Seq::new(&self.0)?)
        } else {
            (&mut Depythonizer::from_object(&self.0)).deserialize_seq(visitor)
        }
    }

    fn deserialize_tuple<V: Visitor<'de>>(self, len: usize, visitor: V) -> Result<V::Value> {
        if self.is_list_or_tuple() && self.0.len()? == len {
            visitor.visit_seq(Seq::new(&self.0)?)
        } else {
            (&mut Depythonizer::from_object(&self.0)).deserialize_tuple(len, visitor)
        }
    }

    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        len: usize,
        visitor: V,
    ) -> Result<V::Value> {
        if self.is_list_or_tuple() && self.0.len()? == len {
            visitor.visit_seq(Seq::new(&self.0)?)
        } else {
            (&mut Depythonizer::from_object(&self.0)).deserialize_tuple_struct(name, len, visitor)
        }
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        if self.0.is_none() {
            visitor.visit_none()
        } else {
            visitor.visit_some(self)
        }
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_unit_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        visitor: V,
    ) -> Result<V::Value> {
        (&mut Depythonizer::from_object(&self.0)).deserialize_unit_struct(name, visitor)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value> {
        (&mut Depythonizer::from_object(&self.0)).deserialize_enum(name, variants, visitor)
    }

    /// Only `True`/`False` (or a numpy boolean) is a boolean: Python's truthiness would read
    /// `"no"`, `NaN` or `[False]` as true.
    fn deserialize_bool<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        if self.0.is_instance_of::<PyBool>() {
            return visitor.visit_bool(self.0.extract::<bool>()?);
        }
        if self.0.hasattr("dtype")? {
            if let Ok(item) = self.0.call_method0("item") {
                if item.is_instance_of::<PyBool>() {
                    return visitor.visit_bool(item.extract::<bool>()?);
                }
            }
        }
        Err(de::Error::invalid_type(
            de::Unexpected::Other("a value that is not a boolean"),
            &"true or false",
        ))
    }

    forward!(
        deserialize_i8,
        deserialize_i16,
        deserialize_i32,
        deserialize_i64,
        deserialize_i128,
        deserialize_u8,
        deserialize_u16,
        deserialize_u32,
        deserialize_u64,
        deserialize_u128,
        deserialize_f32,
        deserialize_f64,
        deserialize_char,
        deserialize_str,
        deserialize_string,
        deserialize_bytes,
        deserialize_byte_buf,
        deserialize_unit,
        deserialize_identifier,
        deserialize_ignored_any,
    );
}

/// A dict's entries in order, each value read by [`Depy`] again.
struct Dict<'py> {
    items: pyo3::types::iter::BoundDictIterator<'py>,
    value: Option<Bound<'py, PyAny>>,
}

impl<'py> Dict<'py> {
    fn new(d: &Bound<'py, PyDict>) -> Self {
        Self {
            items: d.clone().into_iter(),
            value: None,
        }
    }
}

impl<'de> MapAccess<'de> for Dict<'_> {
    type Error = PythonizeError;

    fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>> {
        match self.items.next() {
            Some((k, v)) => {
                self.value = Some(v);
                seed.deserialize(Depy(k)).map(Some)
            }
            None => Ok(None),
        }
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value> {
        let v = self.value.take().ok_or_else(|| {
            <PythonizeError as de::Error>::custom("a dict value read before its key")
        })?;
        seed.deserialize(Depy(plain(v)?))
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.items.len())
    }
}

/// A list's or tuple's items, each read by [`Depy`] again.
struct Seq<'py> {
    items: Bound<'py, pyo3::types::PyIterator>,
    left: usize,
}

impl<'py> Seq<'py> {
    fn new(obj: &Bound<'py, PyAny>) -> Result<Self> {
        Ok(Self {
            left: obj.len()?,
            items: obj.try_iter()?,
        })
    }
}

impl<'de> SeqAccess<'de> for Seq<'_> {
    type Error = PythonizeError;

    fn next_element_seed<T: DeserializeSeed<'de>>(&mut self, seed: T) -> Result<Option<T::Value>> {
        match self.items.next() {
            Some(item) => {
                self.left = self.left.saturating_sub(1);
                seed.deserialize(Depy(plain(item?)?)).map(Some)
            }
            None => Ok(None),
        }
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.left)
    }
}
