//! Plain Python values (dicts, lists, numbers, strings) to and from the library's serde types.
//!
//! Settings and descriptions of the library are plain serde structs; from Python they are
//! dicts with the same field names (missing fields take their defaults, unknown fields are
//! errors where the Rust type says so). The conversion walks the Python value itself rather
//! than going through `json.dumps`, so that a NaN or an infinity is refused with the path of
//! the field that holds it (`settings.trust_length`), and NumPy scalars and arrays are read as
//! the numbers and lists they hold.

use crate::error::{invalid, wrong_type};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::{Map, Number, Value};

/// Reads `obj` as a `T`; `name` is the argument's name in errors (`settings.reach.space`).
pub(crate) fn from_py<T: DeserializeOwned>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<T> {
    deserialize(to_value(obj, name)?, name)
}

fn deserialize<T: DeserializeOwned>(value: Value, name: &str) -> PyResult<T> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let field = if path == "." {
            name.to_owned()
        } else {
            format!("{name}.{path}")
        };
        invalid(format!("`{field}`: {}", e.inner()))
    })
}

/// Reads an optional settings dict over `T::default()`: fields it leaves out keep their
/// defaults (at any depth), and a field the defaults do not have is an error naming it (a
/// typo never passes silently, whether or not the Rust type denies unknown fields).
pub(crate) fn settings<T: Serialize + DeserializeOwned + Default>(
    obj: Option<&Bound<'_, PyAny>>,
    name: &str,
) -> PyResult<T> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(T::default());
    };
    let mut base = serde_json::to_value(T::default()).map_err(|e| invalid(e.to_string()))?;
    let given = to_value(obj, name)?;
    overlay_value(&mut base, given, name)?;
    deserialize(base, name)
}

/// Writes `given` over `base`: objects field by field (unknown fields are errors), anything
/// else replaced whole.
pub(crate) fn overlay_value(base: &mut Value, given: Value, path: &str) -> PyResult<()> {
    match (base, given) {
        // An internally tagged enum (`{"kind": "cauchy", "scale": ..}`) given with another
        // variant than the default's replaces it whole: its fields are the new variant's.
        (Value::Object(b), Value::Object(g))
            if g.get("kind").is_some_and(|k| b.get("kind") != Some(k)) =>
        {
            *b = g;
            Ok(())
        }
        (Value::Object(b), Value::Object(g)) => {
            for (k, v) in g {
                let field = format!("{path}.{k}");
                match b.get_mut(&k) {
                    Some(slot) => overlay_value(slot, v, &field)?,
                    None => {
                        let known: Vec<&str> = b.keys().map(String::as_str).collect();
                        return Err(invalid(format!(
                            "`{field}` is not a setting; expected one of: {}",
                            known.join(", ")
                        )));
                    }
                }
            }
            Ok(())
        }
        (slot, v) => {
            *slot = v;
            Ok(())
        }
    }
}

/// A serde value as plain Python objects (dicts, lists, floats, ints, strings, `None`).
pub(crate) fn to_py<'py, T: Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let v = serde_json::to_value(value).map_err(|e| invalid(e.to_string()))?;
    from_value(py, &v)
}

fn to_value(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<Value> {
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if let Ok(i) = obj.cast::<PyInt>() {
        if let Ok(v) = i.extract::<i64>() {
            return Ok(Value::Number(v.into()));
        }
        if let Ok(v) = i.extract::<u64>() {
            return Ok(Value::Number(v.into()));
        }
        return Err(invalid(format!("`{path}`: integer {i} is out of range")));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        return finite(f.value(), path);
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut map = Map::new();
        for (k, v) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| wrong_type(format!("`{path}`: dict keys must be strings, got {k}")))?;
            let value = to_value(&v, &format!("{path}.{key}"))?;
            map.insert(key, value);
        }
        return Ok(Value::Object(map));
    }
    if obj.cast::<PyList>().is_ok() || obj.cast::<PyTuple>().is_ok() {
        let mut out = Vec::new();
        for (i, item) in obj.try_iter()?.enumerate() {
            out.push(to_value(&item?, &format!("{path}[{i}]"))?);
        }
        return Ok(Value::Array(out));
    }
    // NumPy scalars and arrays: the Python numbers and lists they hold.
    if obj.hasattr("tolist")? {
        let plain = obj.call_method0("tolist")?;
        if !plain.is(obj) {
            return to_value(&plain, path);
        }
    }
    Err(wrong_type(format!(
        "`{path}`: expected a number, string, bool, list, dict or None, got {}",
        obj.get_type().name()?
    )))
}

fn finite(v: f64, path: &str) -> PyResult<Value> {
    Number::from_f64(v)
        .map(Value::Number)
        .ok_or_else(|| invalid(format!("`{path}` = {v}: must be finite")))
}

fn from_value<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64(), n.as_f64()) {
            (Some(i), _, _) => i.into_pyobject(py)?.into_any(),
            (_, Some(u), _) => u.into_pyobject(py)?.into_any(),
            (_, _, Some(f)) => PyFloat::new(py, f).into_any(),
            _ => return Err(invalid(format!("number {n} has no Python value"))),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(from_value(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, item) in map {
                dict.set_item(k, from_value(py, item)?)?;
            }
            dict.into_any()
        }
    })
}
