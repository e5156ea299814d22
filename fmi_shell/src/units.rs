//! The units the FMUs may declare, with their SI base-unit exponents for the
//! `<UnitDefinitions>` of modelDescription.xml (FMI 2.0 §2.2.2).

/// A unit definition: name, exponents of (kg, m, s, A, K, rad), factor, offset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitDef {
    pub name: &'static str,
    pub kg: i8,
    pub m: i8,
    pub s: i8,
    pub a: i8,
    pub k: i8,
    pub rad: i8,
    pub factor: f64,
    pub offset: f64,
}

const fn unit(name: &'static str, kg: i8, m: i8, s: i8, a: i8, k: i8, rad: i8) -> UnitDef {
    UnitDef { name, kg, m, s, a, k, rad, factor: 1.0, offset: 0.0 }
}

/// Every unit known to the shell.
pub const UNITS: &[UnitDef] = &[
    unit("s", 0, 0, 1, 0, 0, 0),
    unit("m", 0, 1, 0, 0, 0, 0),
    unit("kg", 1, 0, 0, 0, 0, 0),
    unit("m/s", 0, 1, -1, 0, 0, 0),
    unit("m/s2", 0, 1, -2, 0, 0, 0),
    unit("rad", 0, 0, 0, 0, 0, 1),
    unit("rad/s", 0, 0, -1, 0, 0, 1),
    unit("N", 1, 1, -2, 0, 0, 0),
    unit("N.m", 1, 2, -2, 0, 0, 0),
    unit("W", 1, 2, -3, 0, 0, 0),
    unit("J", 1, 2, -2, 0, 0, 0),
    unit("A", 0, 0, 0, 1, 0, 0),
    unit("V", 1, 2, -3, -1, 0, 0),
    unit("Ohm", 1, 2, -3, -2, 0, 0),
    unit("A.h", 0, 0, 1, 1, 0, 0),
    unit("kg/s", 1, 0, -1, 0, 0, 0),
    unit("K", 0, 0, 0, 0, 1, 0),
    UnitDef { name: "degC", offset: 273.15, ..unit("degC", 0, 0, 0, 0, 1, 0) },
    unit("1", 0, 0, 0, 0, 0, 0),
];

/// The definition of `name`, if the shell knows it.
pub fn lookup(name: &str) -> Option<&'static UnitDef> {
    UNITS.iter().find(|u| u.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_units_are_consistent() {
        // W = N.m/s and V = W/A: the exponents must agree.
        let (w, nm, v, a) = (lookup("W"), lookup("N.m"), lookup("V"), lookup("A"));
        let (Some(w), Some(nm), Some(v), Some(a)) = (w, nm, v, a) else {
            unreachable!("units missing from the table");
        };
        assert_eq!((w.kg, w.m, w.s), (nm.kg, nm.m, nm.s - 1));
        assert_eq!((v.kg, v.m, v.s, v.a), (w.kg, w.m, w.s, w.a - a.a));
        assert!(lookup("furlong").is_none());
        assert_eq!(lookup("degC").map(|u| u.offset), Some(273.15));
    }
}
