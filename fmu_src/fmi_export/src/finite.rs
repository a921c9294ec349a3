//! A check that every floating-point number inside a value is finite, by walking the value's
//! `Serialize` implementation: the content check a model runs on a restored state without
//! listing its fields by hand.

use serde::ser::{self, Serialize};
use std::fmt::Display;

/// `Err` names the first NaN or infinity found (its position in serialization order).
pub fn check_finite<T: Serialize + ?Sized>(value: &T) -> Result<(), NonFinite> {
    value.serialize(&mut Walker { position: 0, path: Vec::new() })
}

/// The first non-finite number and where it sits.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{value} at {path} (number {position} of the state) is not finite")]
pub struct NonFinite {
    pub value: f64,
    pub position: usize,
    pub path: String,
}

impl ser::Error for NonFinite {
    fn custom<T: Display>(msg: T) -> Self {
        NonFinite { value: f64::NAN, position: 0, path: msg.to_string() }
    }
}

struct Walker {
    position: usize,
    path: Vec<&'static str>,
}

impl Walker {
    fn number(&mut self, x: f64) -> Result<(), NonFinite> {
        self.position += 1;
        if x.is_finite() {
            Ok(())
        } else {
            Err(NonFinite { value: x, position: self.position, path: self.path.join(".") })
        }
    }
}

type R = Result<(), NonFinite>;

impl ser::Serializer for &mut Walker {
    type Ok = ();
    type Error = NonFinite;
    type SerializeSeq = Self;
    type SerializeTuple = Self;
    type SerializeTupleStruct = Self;
    type SerializeTupleVariant = Self;
    type SerializeMap = Self;
    type SerializeStruct = Self;
    type SerializeStructVariant = Self;

    fn serialize_bool(self, _: bool) -> R {
        Ok(())
    }
    fn serialize_i8(self, _: i8) -> R {
        Ok(())
    }
    fn serialize_i16(self, _: i16) -> R {
        Ok(())
    }
    fn serialize_i32(self, _: i32) -> R {
        Ok(())
    }
    fn serialize_i64(self, _: i64) -> R {
        Ok(())
    }
    fn serialize_u8(self, _: u8) -> R {
        Ok(())
    }
    fn serialize_u16(self, _: u16) -> R {
        Ok(())
    }
    fn serialize_u32(self, _: u32) -> R {
        Ok(())
    }
    fn serialize_u64(self, _: u64) -> R {
        Ok(())
    }
    fn serialize_i128(self, _: i128) -> R {
        Ok(())
    }
    fn serialize_u128(self, _: u128) -> R {
        Ok(())
    }
    fn serialize_f32(self, x: f32) -> R {
        self.number(f64::from(x))
    }
    fn serialize_f64(self, x: f64) -> R {
        self.number(x)
    }
    fn serialize_char(self, _: char) -> R {
        Ok(())
    }
    fn serialize_str(self, _: &str) -> R {
        Ok(())
    }
    fn serialize_bytes(self, _: &[u8]) -> R {
        Ok(())
    }
    fn serialize_none(self) -> R {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> R {
        value.serialize(self)
    }
    fn serialize_unit(self) -> R {
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> R {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> R {
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, value: &T) -> R {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        v: &'static str,
        value: &T,
    ) -> R {
        self.path.push(v);
        value.serialize(&mut *self)?;
        self.path.pop();
        Ok(())
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self, NonFinite> {
        Ok(self)
    }
    fn serialize_tuple(self, _: usize) -> Result<Self, NonFinite> {
        Ok(self)
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Self, NonFinite> {
        Ok(self)
    }
    fn serialize_tuple_variant(self, _: &'static str, _: u32, _: &'static str, _: usize) -> Result<Self, NonFinite> {
        Ok(self)
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self, NonFinite> {
        Ok(self)
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, NonFinite> {
        Ok(self)
    }
    fn serialize_struct_variant(self, _: &'static str, _: u32, _: &'static str, _: usize) -> Result<Self, NonFinite> {
        Ok(self)
    }
}

macro_rules! elements {
    ($($trait:ident :: $method:ident),*) => {$(
        impl ser::$trait for &mut Walker {
            type Ok = ();
            type Error = NonFinite;
            fn $method<T: Serialize + ?Sized>(&mut self, value: &T) -> R {
                value.serialize(&mut **self)
            }
            fn end(self) -> R {
                Ok(())
            }
        }
    )*};
}
elements!(
    SerializeSeq::serialize_element,
    SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field,
    SerializeTupleVariant::serialize_field
);

macro_rules! fields {
    ($($trait:ident),*) => {$(
        impl ser::$trait for &mut Walker {
            type Ok = ();
            type Error = NonFinite;
            fn serialize_field<T: Serialize + ?Sized>(&mut self, key: &'static str, value: &T) -> R {
                self.path.push(key);
                value.serialize(&mut **self)?;
                self.path.pop();
                Ok(())
            }
            fn end(self) -> R {
                Ok(())
            }
        }
    )*};
}
fields!(SerializeStruct, SerializeStructVariant);

impl ser::SerializeMap for &mut Walker {
    type Ok = ();
    type Error = NonFinite;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> R {
        key.serialize(&mut **self)
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> R {
        value.serialize(&mut **self)
    }
    fn end(self) -> R {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Serialize;

    #[derive(Serialize)]
    struct Inner {
        x: f64,
        v: Vec<f64>,
    }
    #[derive(Serialize)]
    enum Kind {
        A(Box<Inner>),
    }
    #[derive(Serialize)]
    struct Outer {
        n: usize,
        inner: Kind,
        opt: Option<f64>,
    }

    #[test]
    fn finds_the_first_non_finite_number_and_names_its_field() {
        let good = Outer { n: 3, inner: Kind::A(Box::new(Inner { x: 1.0, v: vec![2.0, 3.0] })), opt: Some(4.0) };
        assert_eq!(check_finite(&good), Ok(()));
        let bad = Outer { n: 3, inner: Kind::A(Box::new(Inner { x: 1.0, v: vec![2.0, f64::NAN] })), opt: None };
        let e = check_finite(&bad).expect_err("NaN found");
        assert_eq!((e.position, e.path.as_str()), (3, "inner.A.v"));
        let inf = Outer { n: 0, inner: Kind::A(Box::new(Inner { x: 0.0, v: vec![] })), opt: Some(f64::INFINITY) };
        assert_eq!(check_finite(&inf).expect_err("inf").path, "opt");
    }
}
