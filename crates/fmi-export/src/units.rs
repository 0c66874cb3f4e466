//! SI units and their display units, as written into `<UnitDefinitions>`.
//!
//! Every interface value is SI; display units only tell importers how to show it
//! (`display = value * factor + offset` in FMI 2 notation, e.g. rad → deg with factor 180/π).

use std::f64::consts::PI;

/// Exponents of the SI base units (FMI `<BaseUnit>`), plus `rad` as FMI allows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BaseUnit {
    pub kg: i8,
    pub m: i8,
    pub s: i8,
    pub rad: i8,
}

/// A display unit of a [`Unit`]: `display = factor * si + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplayUnit {
    pub name: &'static str,
    pub factor: f64,
    pub offset: f64,
}

/// An SI unit with its display units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    pub name: &'static str,
    /// Physical quantity; names the FMI 3 `<Float64Type>` that carries this unit.
    pub quantity: &'static str,
    pub base: BaseUnit,
    pub display: &'static [DisplayUnit],
}

const fn base(kg: i8, m: i8, s: i8, rad: i8) -> BaseUnit {
    BaseUnit { kg, m, s, rad }
}

const fn du(name: &'static str, factor: f64) -> DisplayUnit {
    DisplayUnit {
        name,
        factor,
        offset: 0.0,
    }
}

pub const RAD: Unit = Unit {
    name: "rad",
    quantity: "Angle",
    base: base(0, 0, 0, 1),
    display: &[du("deg", 180.0 / PI)],
};
pub const M: Unit = Unit {
    name: "m",
    quantity: "Length",
    base: base(0, 1, 0, 0),
    display: &[du("mm", 1e3)],
};
pub const S: Unit = Unit {
    name: "s",
    quantity: "Time",
    base: base(0, 0, 1, 0),
    display: &[du("ms", 1e3)],
};
pub const PER_S: Unit = Unit {
    name: "1/s",
    quantity: "Frequency",
    base: base(0, 0, -1, 0),
    display: &[],
};
pub const RAD_PER_S: Unit = Unit {
    name: "rad/s",
    quantity: "AngularVelocity",
    base: base(0, 0, -1, 1),
    display: &[du("deg/s", 180.0 / PI), du("rpm", 30.0 / PI)],
};
pub const M_PER_S: Unit = Unit {
    name: "m/s",
    quantity: "Velocity",
    base: base(0, 1, -1, 0),
    display: &[du("mm/s", 1e3)],
};
pub const N_M: Unit = Unit {
    name: "N.m",
    quantity: "Torque",
    base: base(1, 2, -2, 0),
    display: &[],
};
pub const N: Unit = Unit {
    name: "N",
    quantity: "Force",
    base: base(1, 1, -2, 0),
    display: &[],
};
pub const KG_M2: Unit = Unit {
    name: "kg.m2",
    quantity: "MomentOfInertia",
    base: base(1, 2, 0, 0),
    display: &[],
};
pub const KG: Unit = Unit {
    name: "kg",
    quantity: "Mass",
    base: base(1, 0, 0, 0),
    display: &[],
};
pub const M_PER_S2: Unit = Unit {
    name: "m/s2",
    quantity: "Acceleration",
    base: base(0, 1, -2, 0),
    display: &[du("mm/s2", 1e3)],
};
/// Gain of a homogenised Jacobian: metres of platform motion per radian of joint motion.
pub const M_PER_RAD: Unit = Unit {
    name: "m/rad",
    quantity: "LengthPerAngle",
    base: base(0, 1, 0, -1),
    display: &[du("mm/deg", 1e3 * PI / 180.0)],
};
