//! The attributes of a model variable that both FMI versions share (FMI 2.0 §2.2.7, FMI 3.0
//! §2.4.7.4), with their spelling in `modelDescription.xml`.

/// Declares an attribute enum with its XML spelling, once: the exporter writes
/// [`attribute`](Causality::attribute), the importer reads with
/// [`from_attribute`](Causality::from_attribute).
macro_rules! attribute_enum {
    ($(#[$meta:meta])* $name:ident { $($(#[$vmeta:meta])* $variant:ident = $text:literal,)+ }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum $name {
            $($(#[$vmeta])* $variant,)+
        }

        impl $name {
            /// Every value, in the standard's order.
            pub const ALL: &'static [$name] = &[$($name::$variant,)+];

            /// The attribute value in `modelDescription.xml`.
            pub fn attribute(self) -> &'static str {
                match self {
                    $($name::$variant => $text,)+
                }
            }

            /// The value an attribute text names; `None` for any other text.
            pub fn from_attribute(text: &str) -> Option<Self> {
                match text {
                    $($text => Some($name::$variant),)+
                    _ => None,
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.attribute())
            }
        }
    };
}

attribute_enum! {
    /// FMI causality: what a variable is to the outside.
    Causality {
        Parameter = "parameter",
        CalculatedParameter = "calculatedParameter",
        Input = "input",
        Output = "output",
        Local = "local",
        Independent = "independent",
        /// FMI 3.0 only (§2.4.7.4): a parameter that sizes arrays.
        StructuralParameter = "structuralParameter",
    }
}

attribute_enum! {
    /// FMI variability: when a variable's value may change.
    Variability {
        Constant = "constant",
        Fixed = "fixed",
        Tunable = "tunable",
        Discrete = "discrete",
        Continuous = "continuous",
    }
}

attribute_enum! {
    /// FMI `initial`: how a variable's start value is determined.
    Initial {
        Exact = "exact",
        Approx = "approx",
        Calculated = "calculated",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spellings of the standard's XML schemas (fmi2ScalarVariable.xsd,
    /// fmi3Variable.xsd), written out rather than derived.
    #[test]
    fn spellings_are_the_schemas() {
        let causalities = [
            "parameter",
            "calculatedParameter",
            "input",
            "output",
            "local",
            "independent",
            "structuralParameter",
        ];
        let names: Vec<&str> = Causality::ALL.iter().map(|c| c.attribute()).collect();
        assert_eq!(names, causalities);
        let names: Vec<&str> = Variability::ALL.iter().map(|v| v.attribute()).collect();
        assert_eq!(
            names,
            ["constant", "fixed", "tunable", "discrete", "continuous"]
        );
        let names: Vec<&str> = Initial::ALL.iter().map(|i| i.attribute()).collect();
        assert_eq!(names, ["exact", "approx", "calculated"]);
    }

    #[test]
    fn reading_inverts_writing() {
        for &c in Causality::ALL {
            assert_eq!(Causality::from_attribute(c.attribute()), Some(c));
        }
        for &v in Variability::ALL {
            assert_eq!(Variability::from_attribute(&v.to_string()), Some(v));
        }
        for &i in Initial::ALL {
            assert_eq!(Initial::from_attribute(i.attribute()), Some(i));
        }
        for wrong in ["", "Parameter", "input ", "state"] {
            assert_eq!(Causality::from_attribute(wrong), None);
        }
        assert_eq!(Variability::from_attribute("Fixed"), None);
        assert_eq!(Initial::from_attribute("none"), None);
    }
}
