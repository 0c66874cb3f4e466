//! The export layer's access table (what get and set admit per value reference) against the
//! checks it is derived from, for every variable of both models.

use prrr::fmi::access::{set_refusal, AccessTable, MODES};
use prrr::fmi::instance::Mode;
use prrr::fmi::variables::VarType;

/// The table agrees with the checks it stands for, for every variable, mode and a set of
/// values around each bound.
#[test]
fn admits_exactly_what_the_checks_allow() {
    for prepared in prrr::models::catalog().models() {
        let table = AccessTable::new(&prepared.variables);
        for v in &prepared.variables {
            let access = table.get(v.vr);
            let mut probes = vec![0.0, 1.0, -1.0, f64::MAX, -f64::MAX, f64::INFINITY];
            probes.extend([f64::NEG_INFINITY, f64::NAN, 1e300, -1e300]);
            for bound in [v.min, v.max].into_iter().flatten() {
                probes.extend([bound, bound.next_up(), bound.next_down()]);
            }
            for mode in MODES {
                for ty in [VarType::Float64, VarType::Int32, VarType::Boolean] {
                    let numbers: Vec<Option<f64>> = match ty {
                        VarType::Boolean => vec![None],
                        _ => probes.iter().map(|&x| Some(x)).collect(),
                    };
                    for x in numbers {
                        let allowed = v.ty == ty
                            && set_refusal(v, mode).is_none()
                            && x.is_none_or(|x| {
                                x.is_finite()
                                    && !v.min.is_some_and(|m| x < m)
                                    && !v.max.is_some_and(|m| x > m)
                            });
                        assert_eq!(
                            access.admits(ty, mode, x),
                            allowed,
                            "{} `{}` set as {ty:?} to {x:?} in {mode:?}",
                            prepared.info().name,
                            v.name
                        );
                    }
                }
            }
        }
        // Value references no variable has admit nothing.
        let unused = (0..).find(|vr| prepared.variable(*vr).is_none()).unwrap();
        for vr in [unused, u32::MAX] {
            assert_eq!(table.get(vr).ty, None);
            assert!(!table
                .get(vr)
                .admits(VarType::Float64, Mode::StepMode, Some(0.0)));
        }
    }
}
