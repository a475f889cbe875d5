//! A serializer that only checks: every `f32`/`f64` of a value must be finite, and nothing
//! may become a JSON `null`.
//!
//! `serde_json` writes NaN and infinities as `null`, which breaks the contract ("no JSON
//! number is ever `null`"); a `None` or a unit would be `null` too. [`check`] walks a value
//! through this serializer before it is written, wrapped in [`serde_path_to_error`] so the
//! refusal names the field (`[0].tip.translation[2]`). Written here because no crate offers
//! it: it is the serde `Serializer` trait with every method accepting, except the float ones
//! and those that serde_json writes as `null` (`None`, `()`, unit structs).

use serde::Serialize;
use serde::ser;
use std::fmt;

/// The first non-finite number (or `null`) of a value: where, and what it was.
#[derive(Debug)]
pub(crate) struct NonFinite {
    /// Path of the number (`.` for the value itself).
    pub(crate) path: String,
    /// The number (NaN, inf or -inf); `None` for a value serde_json would write as `null`.
    pub(crate) value: Option<f64>,
}

/// Checks that every float in `value` is finite and that nothing in it is `null`.
///
/// # Errors
/// [`NonFinite`] with the path of the first one that is not.
pub(crate) fn check<T: Serialize + ?Sized>(value: &T) -> Result<(), NonFinite> {
    serde_path_to_error::serialize(value, Check).map_err(|e| NonFinite {
        path: e.path().to_string(),
        value: e.inner().0,
    })
}

/// The serializer: accepts everything but a non-finite float.
#[derive(Clone, Copy)]
struct Check;

/// Its error: the offending number, `None` for a `null` (or NaN for a custom error raised by
/// a `Serialize` impl).
#[derive(Debug)]
struct Found(Option<f64>);

impl fmt::Display for Found {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(v) => write!(f, "{v} is not finite"),
            None => f.write_str("null"),
        }
    }
}

impl std::error::Error for Found {}

impl ser::Error for Found {
    fn custom<T: fmt::Display>(_msg: T) -> Self {
        Self(Some(f64::NAN))
    }
}

fn float(v: f64) -> Result<(), Found> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Found(Some(v)))
    }
}

macro_rules! accept {
    ($($name:ident: $t:ty),*) => {
        $(fn $name(self, _v: $t) -> Result<(), Found> { Ok(()) })*
    };
}

impl ser::Serializer for Check {
    type Ok = ();
    type Error = Found;
    type SerializeSeq = Self;
    type SerializeTuple = Self;
    type SerializeTupleStruct = Self;
    type SerializeTupleVariant = Self;
    type SerializeMap = Self;
    type SerializeStruct = Self;
    type SerializeStructVariant = Self;

    accept!(serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32,
        serialize_i64: i64, serialize_i128: i128, serialize_u8: u8, serialize_u16: u16,
        serialize_u32: u32, serialize_u64: u64, serialize_u128: u128, serialize_char: char,
        serialize_str: &str, serialize_bytes: &[u8]);

    fn serialize_f32(self, v: f32) -> Result<(), Found> {
        float(f64::from(v))
    }
    fn serialize_f64(self, v: f64) -> Result<(), Found> {
        float(v)
    }
    fn serialize_none(self) -> Result<(), Found> {
        Err(Found(None))
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), Found> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), Found> {
        Err(Found(None))
    }
    fn serialize_unit_struct(self, _name: &'static str) -> Result<(), Found> {
        Err(Found(None))
    }
    fn serialize_unit_variant(
        self,
        _name: &'static str,
        _index: u32,
        _variant: &'static str,
    ) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        value: &T,
    ) -> Result<(), Found> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        _index: u32,
        _variant: &'static str,
        value: &T,
    ) -> Result<(), Found> {
        value.serialize(self)
    }
    fn serialize_seq(self, _len: Option<usize>) -> Result<Self, Found> {
        Ok(self)
    }
    fn serialize_tuple(self, _len: usize) -> Result<Self, Found> {
        Ok(self)
    }
    fn serialize_tuple_struct(self, _name: &'static str, _len: usize) -> Result<Self, Found> {
        Ok(self)
    }
    fn serialize_tuple_variant(
        self,
        _name: &'static str,
        _index: u32,
        _variant: &'static str,
        _len: usize,
    ) -> Result<Self, Found> {
        Ok(self)
    }
    fn serialize_map(self, _len: Option<usize>) -> Result<Self, Found> {
        Ok(self)
    }
    fn serialize_struct(self, _name: &'static str, _len: usize) -> Result<Self, Found> {
        Ok(self)
    }
    fn serialize_struct_variant(
        self,
        _name: &'static str,
        _index: u32,
        _variant: &'static str,
        _len: usize,
    ) -> Result<Self, Found> {
        Ok(self)
    }
}

impl ser::SerializeSeq for Check {
    type Ok = ();
    type Error = Found;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
        value.serialize(*self)
    }
    fn end(self) -> Result<(), Found> {
        Ok(())
    }
}

impl ser::SerializeTuple for Check {
    type Ok = ();
    type Error = Found;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
        value.serialize(*self)
    }
    fn end(self) -> Result<(), Found> {
        Ok(())
    }
}

impl ser::SerializeTupleStruct for Check {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
        value.serialize(*self)
    }
    fn end(self) -> Result<(), Found> {
        Ok(())
    }
}

impl ser::SerializeTupleVariant for Check {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
        value.serialize(*self)
    }
    fn end(self) -> Result<(), Found> {
        Ok(())
    }
}

impl ser::SerializeMap for Check {
    type Ok = ();
    type Error = Found;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), Found> {
        key.serialize(*self)
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
        value.serialize(*self)
    }
    fn end(self) -> Result<(), Found> {
        Ok(())
    }
}

impl ser::SerializeStruct for Check {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        _key: &'static str,
        value: &T,
    ) -> Result<(), Found> {
        value.serialize(*self)
    }
    fn end(self) -> Result<(), Found> {
        Ok(())
    }
}

impl ser::SerializeStructVariant for Check {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        _key: &'static str,
        value: &T,
    ) -> Result<(), Found> {
        value.serialize(*self)
    }
    fn end(self) -> Result<(), Found> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Pose {
        translation: [f64; 3],
    }

    #[test]
    fn names_the_first_non_finite_number() {
        assert!(
            check(&vec![Pose {
                translation: [1.0, 2.0, 3.0]
            }])
            .is_ok()
        );
        let bad = vec![
            Pose {
                translation: [0.0; 3],
            },
            Pose {
                translation: [0.0, f64::INFINITY, f64::NAN],
            },
        ];
        let e = check(&bad).unwrap_err();
        assert_eq!(e.path, "[1].translation[1]");
        assert_eq!(e.value, Some(f64::INFINITY));
        let mut map = std::collections::BTreeMap::new();
        map.insert("joint", f64::NAN);
        assert_eq!(check(&map).unwrap_err().path, "joint");
        assert_eq!(check(&f64::NEG_INFINITY).unwrap_err().path, ".");
        assert!(check(&Some(f32::NAN)).is_err());
        let e = check(&vec![Some(1.0), None::<f64>]).unwrap_err();
        assert_eq!((e.path.as_str(), e.value), ("[1]", None));
        assert!(check(&()).is_err());
        assert!(check(&Some("text")).is_ok());
    }
}
