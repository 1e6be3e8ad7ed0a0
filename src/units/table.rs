//! The unit table: every unit symbol bgc knows, its dimension and its
//! factor to SI, and the SI prefixes.
//!
//! This table is the reference; `docs/language.md` (section 9) lists the
//! same units, and `tests/units.rs` checks that the two agree. Factors are
//! the exact definitions (the inch is 0.0254 m, the pound 0.45359237 kg,
//! standard gravity 9.80665 m/s^2).

use super::dim::Dim;
use super::scale::Scale;

/// What a symbol means.
#[derive(Debug, Clone, Copy)]
pub struct Entry {
    /// The symbol as written (`Pa`, `L`).
    pub symbol: &'static str,
    /// The unit's name in words (`pascal`).
    pub name: &'static str,
    /// The dimension it measures.
    pub dim: Dim,
    /// Its factor to SI.
    pub scale: Scale,
    /// Whether SI prefixes apply (`mm`, `kPa`, `mbar`).
    pub prefixes: bool,
    /// For a temperature scale (`degC`, `degF`): the value added, in the
    /// unit, before scaling to kelvin. Such a unit stands alone.
    pub offset: Option<f64>,
}

const fn e(
    symbol: &'static str,
    name: &'static str,
    dim: [i64; 7],
    scale: Scale,
    prefixes: bool,
) -> Entry {
    Entry {
        symbol,
        name,
        dim: Dim::of(dim),
        scale,
        prefixes,
        offset: None,
    }
}

const ONE: Scale = Scale::ONE;
const fn r(num: i128, den: i128) -> Scale {
    Scale::ratio(num, den)
}

// Dimension vectors [kg, m, s, A, K, mol, cd].
const NONE: [i64; 7] = [0; 7];
const MASS: [i64; 7] = [1, 0, 0, 0, 0, 0, 0];
const LENGTH: [i64; 7] = [0, 1, 0, 0, 0, 0, 0];
const TIME: [i64; 7] = [0, 0, 1, 0, 0, 0, 0];
const CURRENT: [i64; 7] = [0, 0, 0, 1, 0, 0, 0];
const TEMPERATURE: [i64; 7] = [0, 0, 0, 0, 1, 0, 0];
const AMOUNT: [i64; 7] = [0, 0, 0, 0, 0, 1, 0];
const LUMINOUS: [i64; 7] = [0, 0, 0, 0, 0, 0, 1];
const FREQUENCY: [i64; 7] = [0, 0, -1, 0, 0, 0, 0];
const FORCE: [i64; 7] = [1, 1, -2, 0, 0, 0, 0];
const PRESSURE: [i64; 7] = [1, -1, -2, 0, 0, 0, 0];
const ENERGY: [i64; 7] = [1, 2, -2, 0, 0, 0, 0];
const POWER: [i64; 7] = [1, 2, -3, 0, 0, 0, 0];
const CHARGE: [i64; 7] = [0, 0, 1, 1, 0, 0, 0];
const VOLTAGE: [i64; 7] = [1, 2, -3, -1, 0, 0, 0];
const CAPACITANCE: [i64; 7] = [-1, -2, 4, 2, 0, 0, 0];
const RESISTANCE: [i64; 7] = [1, 2, -3, -2, 0, 0, 0];
const CONDUCTANCE: [i64; 7] = [-1, -2, 3, 2, 0, 0, 0];
const FLUX: [i64; 7] = [1, 2, -2, -1, 0, 0, 0];
const FLUX_DENSITY: [i64; 7] = [1, 0, -2, -1, 0, 0, 0];
const INDUCTANCE: [i64; 7] = [1, 2, -2, -2, 0, 0, 0];
const VOLUME: [i64; 7] = [0, 3, 0, 0, 0, 0, 0];
const VOLUME_FLOW: [i64; 7] = [0, 3, -1, 0, 0, 0, 0];
const KINEMATIC_VISCOSITY: [i64; 7] = [0, 2, -1, 0, 0, 0, 0];
const DYNAMIC_VISCOSITY: [i64; 7] = [1, -1, -1, 0, 0, 0, 0];

/// The pound-force in newtons: 0.45359237 kg * 9.80665 m/s^2.
const LBF: Scale = r(45_359_237 * 980_665, 10_000_000_000_000);
/// The US gallon in cubic metres: 231 in^3.
const GALLON: Scale = r(231 * 16_387_064, 1_000_000_000_000);

/// Every unit symbol, in the order of the documentation's table.
pub const UNITS: &[Entry] = &[
    // SI base units (the kilogram is the prefixed gram).
    e("m", "metre", LENGTH, ONE, true),
    e("g", "gram", MASS, r(1, 1000), true),
    e("s", "second", TIME, ONE, true),
    e("A", "ampere", CURRENT, ONE, true),
    e("K", "kelvin", TEMPERATURE, ONE, true),
    e("mol", "mole", AMOUNT, ONE, true),
    e("cd", "candela", LUMINOUS, ONE, true),
    // SI derived units.
    e("rad", "radian", NONE, ONE, true),
    e("sr", "steradian", NONE, ONE, false),
    e("Hz", "hertz", FREQUENCY, ONE, true),
    e("N", "newton", FORCE, ONE, true),
    e("Pa", "pascal", PRESSURE, ONE, true),
    e("J", "joule", ENERGY, ONE, true),
    e("W", "watt", POWER, ONE, true),
    e("C", "coulomb", CHARGE, ONE, true),
    e("V", "volt", VOLTAGE, ONE, true),
    e("F", "farad", CAPACITANCE, ONE, true),
    e("ohm", "ohm", RESISTANCE, ONE, true),
    e("Ω", "ohm", RESISTANCE, ONE, true),
    e("S", "siemens", CONDUCTANCE, ONE, true),
    e("Wb", "weber", FLUX, ONE, true),
    e("T", "tesla", FLUX_DENSITY, ONE, true),
    e("H", "henry", INDUCTANCE, ONE, true),
    // Units accepted with SI.
    e("min", "minute", TIME, r(60, 1), false),
    e("h", "hour", TIME, r(3600, 1), false),
    e("d", "day", TIME, r(86_400, 1), false),
    e("L", "litre", VOLUME, r(1, 1000), true),
    e("l", "litre", VOLUME, r(1, 1000), true),
    e("t", "tonne", MASS, r(1000, 1), false),
    e("bar", "bar", PRESSURE, r(100_000, 1), true),
    e(
        "deg",
        "degree of angle",
        NONE,
        Scale::pi_ratio(1, 180),
        false,
    ),
    e("°", "degree of angle", NONE, Scale::pi_ratio(1, 180), false),
    e("rev", "revolution", NONE, Scale::pi_ratio(2, 1), false),
    e(
        "rpm",
        "revolution per minute",
        FREQUENCY,
        Scale::pi_ratio(1, 30),
        false,
    ),
    e("Wh", "watt hour", ENERGY, r(3600, 1), true),
    e("Ah", "ampere hour", CHARGE, r(3600, 1), true),
    e(
        "eV",
        "electronvolt",
        ENERGY,
        r(1_602_176_634, 10_000_000_000_000_000_000_000_000_000),
        true,
    ),
    e(
        "cal",
        "calorie (thermochemical)",
        ENERGY,
        r(4184, 1000),
        true,
    ),
    e("%", "percent", NONE, r(1, 100), false),
    e("ppm", "part per million", NONE, r(1, 1_000_000), false),
    // Hydraulics and fluids.
    e("cc", "cubic centimetre", VOLUME, r(1, 1_000_000), false),
    e("St", "stokes", KINEMATIC_VISCOSITY, r(1, 10_000), true),
    e("P", "poise", DYNAMIC_VISCOSITY, r(1, 10), true),
    e("atm", "standard atmosphere", PRESSURE, r(101_325, 1), false),
    e("Torr", "torr", PRESSURE, r(101_325, 760), false),
    e(
        "mmHg",
        "millimetre of mercury",
        PRESSURE,
        r(133_322_387_415, 1_000_000_000),
        false,
    ),
    e(
        "psi",
        "pound-force per square inch",
        PRESSURE,
        r(45_359_237 * 980_665, 100_000 * 64_516),
        false,
    ),
    e("gal", "US gallon", VOLUME, GALLON, false),
    e(
        "gpm",
        "US gallon per minute",
        VOLUME_FLOW,
        r(231 * 16_387_064, 60_000_000_000_000),
        false,
    ),
    // Imperial and US customary.
    e("in", "inch", LENGTH, r(254, 10_000), false),
    e("ft", "foot", LENGTH, r(3048, 10_000), false),
    e("yd", "yard", LENGTH, r(9144, 10_000), false),
    e("mi", "mile", LENGTH, r(1_609_344, 1000), false),
    e("lb", "pound", MASS, r(45_359_237, 100_000_000), false),
    e("lbf", "pound-force", FORCE, LBF, false),
    e("kgf", "kilogram-force", FORCE, r(980_665, 100_000), false),
    e(
        "hp",
        "horsepower (mechanical, 550 ft lbf/s)",
        POWER,
        r(
            550 * 3048 * 45_359_237 * 980_665,
            10_000 * 10_000_000_000_000,
        ),
        false,
    ),
    e("degR", "degree Rankine", TEMPERATURE, r(5, 9), false),
    Entry {
        offset: Some(273.15),
        ..e("degC", "degree Celsius", TEMPERATURE, ONE, false)
    },
    Entry {
        offset: Some(273.15),
        ..e("°C", "degree Celsius", TEMPERATURE, ONE, false)
    },
    Entry {
        offset: Some(459.67),
        ..e("degF", "degree Fahrenheit", TEMPERATURE, r(5, 9), false)
    },
    Entry {
        offset: Some(459.67),
        ..e("°F", "degree Fahrenheit", TEMPERATURE, r(5, 9), false)
    },
];

/// The SI prefixes, longest first where one starts another (`da` before `d`).
pub const PREFIXES: &[(&str, &str, Scale)] = &[
    ("Y", "yotta", r(1_000_000_000_000_000_000_000_000, 1)),
    ("Z", "zetta", r(1_000_000_000_000_000_000_000, 1)),
    ("E", "exa", r(1_000_000_000_000_000_000, 1)),
    ("P", "peta", r(1_000_000_000_000_000, 1)),
    ("T", "tera", r(1_000_000_000_000, 1)),
    ("G", "giga", r(1_000_000_000, 1)),
    ("M", "mega", r(1_000_000, 1)),
    ("k", "kilo", r(1000, 1)),
    ("h", "hecto", r(100, 1)),
    ("da", "deca", r(10, 1)),
    ("d", "deci", r(1, 10)),
    ("c", "centi", r(1, 100)),
    ("m", "milli", r(1, 1000)),
    ("u", "micro", r(1, 1_000_000)),
    ("µ", "micro", r(1, 1_000_000)),
    ("μ", "micro", r(1, 1_000_000)),
    ("n", "nano", r(1, 1_000_000_000)),
    ("p", "pico", r(1, 1_000_000_000_000)),
    ("f", "femto", r(1, 1_000_000_000_000_000)),
    ("a", "atto", r(1, 1_000_000_000_000_000_000)),
    ("z", "zepto", r(1, 1_000_000_000_000_000_000_000)),
    ("y", "yocto", r(1, 1_000_000_000_000_000_000_000_000)),
];

/// What a symbol means: the entry (for its dimension and offset) and the
/// factor including the prefix.
#[derive(Debug, Clone, Copy)]
pub struct Found {
    /// The unit of the table.
    pub entry: &'static Entry,
    /// The factor to SI, the prefix's included.
    pub scale: Scale,
}

/// Looks a symbol up: a unit of the table, or an SI prefix and a unit that
/// takes prefixes. A whole symbol wins over a prefixed reading (`min` is
/// the minute, `Pa` the pascal, `cd` the candela).
pub fn lookup(symbol: &str) -> Option<Found> {
    if let Some(entry) = UNITS.iter().find(|u| u.symbol == symbol) {
        return Some(Found {
            entry,
            scale: entry.scale,
        });
    }
    for (prefix, _, factor) in PREFIXES {
        if let Some(rest) = symbol.strip_prefix(prefix) {
            if let Some(entry) = UNITS.iter().find(|u| u.symbol == rest && u.prefixes) {
                return Some(Found {
                    entry,
                    scale: factor.times(entry.scale),
                });
            }
        }
    }
    None
}

/// Common ways of writing a unit that bgc spells otherwise.
const ALIASES: &[(&str, &str)] = &[
    ("sec", "s"),
    ("secs", "s"),
    ("hr", "h"),
    ("hrs", "h"),
    ("mins", "min"),
    ("lpm", "L/min"),
    ("LPM", "L/min"),
    ("l/m", "L/min"),
    ("liter", "L"),
    ("litre", "L"),
    ("liters", "L"),
    ("litres", "L"),
    ("micron", "um"),
    ("microns", "um"),
    ("inch", "in"),
    ("inches", "in"),
    ("degree", "deg"),
    ("degrees", "deg"),
    ("ohms", "ohm"),
    ("Ohm", "ohm"),
    ("bars", "bar"),
    ("psig", "psi"),
    ("psia", "psi"),
    ("Nm", "N m"),
    ("Ns", "N s"),
    ("kgm", "kg m"),
    ("celsius", "degC"),
    ("Celsius", "degC"),
    ("C°", "degC"),
    ("fahrenheit", "degF"),
    ("kelvin", "K"),
    ("rps", "rev/s"),
    ("RPM", "rpm"),
    ("cm3", "cm^3"),
    ("mm2", "mm^2"),
    ("m2", "m^2"),
    ("m3", "m^3"),
];

/// The symbol a user probably meant by an unknown one: a known alias, the
/// same symbol in another case (`kpa` for `kPa`), or the closest symbol by
/// edit distance among the units and their common prefixed forms.
pub fn suggest(symbol: &str) -> Option<String> {
    if let Some((_, to)) = ALIASES.iter().find(|(from, _)| *from == symbol) {
        return Some(to.to_string());
    }
    let mut candidates: Vec<String> = UNITS.iter().map(|u| u.symbol.to_string()).collect();
    for (prefix, _, _) in PREFIXES.iter().filter(|p| "kMGmunc".contains(p.0)) {
        for unit in UNITS.iter().filter(|u| u.prefixes) {
            candidates.push(format!("{prefix}{}", unit.symbol));
        }
    }
    let n_plain = UNITS.len();
    let lower = symbol.to_lowercase();
    if let Some(same) = candidates.iter().find(|c| c.to_lowercase() == lower) {
        return Some(same.clone());
    }
    // A plain unit wins over a prefixed one at the same distance (`psl` is
    // `psi`, not `ps`).
    crate::diagnostics::suggest(symbol, candidates[..n_plain].iter())
        .or_else(|| crate::diagnostics::suggest(symbol, candidates[n_plain..].iter()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_definitions() {
        let close = |symbol: &str, si: f64| {
            let found = lookup(symbol).unwrap_or_else(|| panic!("{symbol} is known"));
            let v = found.scale.value();
            assert!((v - si).abs() <= 1e-12 * si.abs(), "{symbol}: {v} vs {si}");
        };
        close("psi", 6894.757293168361);
        close("lbf", 4.4482216152605);
        close("gal", 3.785411784e-3);
        close("gpm", 3.785411784e-3 / 60.0);
        close("hp", 745.699_871_582_270_2);
        close("mmHg", 133.322387415);
        close("kg", 1.0);
        close("mm", 1e-3);
        close("kPa", 1e3);
        close("mbar", 100.0);
        close("uF", 1e-6);
        close("µm", 1e-6);
        close("cSt", 1e-6);
        close("rpm", 2.0 * std::f64::consts::PI / 60.0);
        close("daN", 10.0);
    }

    #[test]
    fn whole_symbols_win_over_prefixes() {
        assert_eq!(lookup("min").unwrap().entry.name, "minute");
        assert_eq!(lookup("cd").unwrap().entry.name, "candela");
        assert_eq!(lookup("Pa").unwrap().entry.name, "pascal");
        assert_eq!(lookup("mmHg").unwrap().entry.name, "millimetre of mercury");
        assert!(lookup("kmin").is_none());
        assert!(lookup("mdeg").is_none());
    }

    #[test]
    fn suggestions() {
        assert_eq!(suggest("kpa").as_deref(), Some("kPa"));
        assert_eq!(suggest("sec").as_deref(), Some("s"));
        assert_eq!(suggest("lpm").as_deref(), Some("L/min"));
        assert_eq!(suggest("psl").as_deref(), Some("psi"));
        assert_eq!(suggest("Pas").as_deref(), Some("Pa"));
    }
}
