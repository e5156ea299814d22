//! Controller layouts: which operating strategy the HCU runs (`hcu.strategy`) and with which
//! driving style (`hcu.style_mode`, `hcu.style_fixed`). One type for what `hevsim run
//! --strategy N --style S` selects, what the SSP package ships as parameter sets
//! (`resources/<key>.ssv`) and what `hevsim study` compares (Ramsauer 2016, chapter 4).

use crate::cosim::Setting;

/// A controller layout: the thesis's initial rule-based strategy, the driveability
/// controller with a fixed or classified driving style, or the predictive charging strategy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// Short name: the SSP parameter-set name and the study's file names.
    pub key: &'static str,
    /// Short label for figure legends and tables.
    pub label: &'static str,
    /// One sentence (the SSV file's description).
    pub description: &'static str,
    /// `hcu.strategy`: 0 initial layout, 1 driveability, 2 with PCS.
    pub strategy: i32,
    /// Fixed driving style 0 eco … 1 sporty (`hcu.style_mode` 1, `hcu.style_fixed`), or
    /// `None`: the classifier decides (`hcu.style_mode` 0, the FMU's default).
    pub style: Option<f64>,
}

pub const INITIAL: Layout = Layout {
    key: "initial",
    label: "initial layout",
    description: "Initial rule-based layout (strategy 0)",
    strategy: 0,
    style: None,
};
pub const ECO: Layout = Layout {
    key: "eco",
    label: "driveability eco",
    description: "Driveability controller, eco style",
    strategy: 1,
    style: Some(0.0),
};
pub const NORMAL: Layout = Layout {
    key: "normal",
    label: "driveability normal",
    description: "Driveability controller, normal style",
    strategy: 1,
    style: Some(0.5),
};
pub const SPORTY: Layout = Layout {
    key: "sporty",
    label: "driveability sporty",
    description: "Driveability controller, sporty style",
    strategy: 1,
    style: Some(1.0),
};
pub const AUTO: Layout = Layout {
    key: "auto",
    label: "driveability, classified style",
    description: "Driveability controller, style from the classifier",
    strategy: 1,
    style: None,
};
pub const PCS: Layout = Layout {
    key: "pcs",
    label: "PCS, classified style",
    description: "Driveability controller with the predictive charging strategy over WLTC class 3b",
    strategy: 2,
    style: None,
};
pub const PCS_ECO: Layout = Layout {
    key: "pcs-eco",
    label: "PCS eco",
    description: "Driveability controller with the predictive charging strategy, eco style",
    strategy: 2,
    style: Some(0.0),
};
pub const PCS_NORMAL: Layout = Layout {
    key: "pcs-normal",
    label: "PCS normal",
    description: "Driveability controller with the predictive charging strategy, normal style",
    strategy: 2,
    style: Some(0.5),
};

/// The HCU settings of a fixed driving style `style` (0 eco, 0.5 normal, 1 sporty):
/// `hcu.style_mode = 1`, `hcu.style_fixed`.
pub fn fixed_style(style: f64) -> [Setting; 2] {
    [
        Setting { name: "hcu.style_mode".to_owned(), value: "1".to_owned() },
        Setting { name: "hcu.style_fixed".to_owned(), value: style.to_string() },
    ]
}

impl Layout {
    /// The HCU settings that select this layout: `hcu.strategy`, and the fixed style if
    /// there is one (without one the FMU's default, the classifier, decides).
    pub fn settings(&self) -> Vec<Setting> {
        let mut s = vec![Setting { name: "hcu.strategy".to_owned(), value: self.strategy.to_string() }];
        if let Some(style) = self.style {
            s.extend(fixed_style(style));
        }
        s
    }

    /// The colour the figures draw this layout in, by driving style: eco green, normal
    /// blue, sporty red, the initial layout and a classified style black.
    pub fn color(&self) -> &'static str {
        match self.style {
            Some(x) if x <= 0.25 => "#2ca02c",
            Some(x) if x < 0.75 => "#1f77b4",
            Some(_) => "#d62728",
            None => "#000000",
        }
    }

    /// Whether the figures draw this layout dashed: the layouts with the PCS.
    pub fn dashed(&self) -> bool {
        self.strategy == 2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_select_strategy_and_fixed_style() {
        let names =
            |l: &Layout| l.settings().into_iter().map(|s| format!("{}={}", s.name, s.value)).collect::<Vec<_>>();
        assert_eq!(names(&INITIAL), ["hcu.strategy=0"]);
        assert_eq!(names(&PCS_NORMAL), ["hcu.strategy=2", "hcu.style_mode=1", "hcu.style_fixed=0.5"]);
        assert_eq!(names(&AUTO), ["hcu.strategy=1"]);
    }

    #[test]
    fn figure_look_follows_style_and_strategy() {
        assert_eq!((ECO.color(), ECO.dashed()), ("#2ca02c", false));
        assert_eq!((PCS_ECO.color(), PCS_ECO.dashed()), ("#2ca02c", true));
        assert_eq!(SPORTY.color(), "#d62728");
        assert_eq!(NORMAL.color(), PCS_NORMAL.color());
        assert_eq!(INITIAL.color(), "#000000");
    }
}
