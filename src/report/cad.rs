//! CAD export: the linkage at its initial pose as DXF (AutoCAD R2000, through the `dxf`
//! crate), for a designer to take into CAD. One layer per body, holding its links as centre
//! lines between its joints and its other points; the joints as circles on `joints`, the
//! fixed pivots as circles on the ground's layer with a triangle below each (the ground
//! mark); slide guides as lines on their body's layer; an actuator as a line on `actuator`;
//! the point names as text on `labels`; units from the problem file's `units`.

use dxf::entities::{Circle, Entity, EntityType, Line, ModelPoint, Text};
use dxf::enums::{AcadVersion, Units};
use dxf::tables::Layer;
use dxf::{Drawing, Point};

use crate::kinematics::{Driver, Mechanism};

/// The DXF text of `mech` at its initial pose, lengths in `units` (`mm`, `cm`, `m`, `in`,
/// `ft`, `um`; any other name, or none, is written unitless).
pub fn linkage_dxf(mech: &Mechanism, units: &str) -> String {
    let mut d = Drawing::new();
    d.header.version = AcadVersion::R2000;
    d.header.default_drawing_units = match units {
        "mm" => Units::Millimeters,
        "cm" => Units::Centimeters,
        "m" => Units::Meters,
        "in" | "inch" => Units::Inches,
        "ft" => Units::Feet,
        "um" | "µm" => Units::Microns,
        _ => Units::Unitless,
    };
    let layer = |d: &mut Drawing, name: &str| {
        d.add_layer(Layer {
            name: name.to_string(),
            ..Default::default()
        });
    };
    for b in &mech.bodies {
        layer(&mut d, &b.name);
    }
    for name in ["joints", "labels", "actuator"] {
        layer(&mut d, name);
    }
    let at = |p: usize| {
        let v = mech.points[p].initial;
        Point::new(v.x, v.y, 0.0)
    };
    let add = |d: &mut Drawing, layer: &str, e: EntityType| {
        let mut e = Entity::new(e);
        e.common.layer = layer.to_string();
        d.add_entity(e);
    };
    let r = 0.02 * mech.length_scale();
    let ground = &mech.bodies[mech.ground].name;
    // Links: each body's joint pairs (the ground's between its pivots).
    for (b, i, j, _) in mech.link_lengths() {
        add(
            &mut d,
            &mech.bodies[b].name,
            EntityType::Line(Line::new(at(i), at(j))),
        );
    }
    let joints: Vec<usize> = (0..mech.points.len())
        .filter(|&p| mech.bodies_of_point(p).len() >= 2 || mech.slides.iter().any(|s| s.point == p))
        .collect();
    for (p, pt) in mech.points.iter().enumerate() {
        let c = at(p);
        if pt.fixed {
            if joints.contains(&p) {
                add(
                    &mut d,
                    ground,
                    EntityType::Circle(Circle::new(c.clone(), r)),
                );
                // The ground mark: a triangle under the pivot.
                let v = |dx: f64, dy: f64| Point::new(c.x + dx * r, c.y + dy * r, 0.0);
                for (a, b) in [
                    (v(0.0, -1.0), v(-1.5, -3.0)),
                    (v(-1.5, -3.0), v(1.5, -3.0)),
                    (v(1.5, -3.0), v(0.0, -1.0)),
                ] {
                    add(&mut d, ground, EntityType::Line(Line::new(a, b)));
                }
            } else {
                add(
                    &mut d,
                    ground,
                    EntityType::ModelPoint(ModelPoint::new(c.clone())),
                );
            }
        } else if joints.contains(&p) {
            add(
                &mut d,
                "joints",
                EntityType::Circle(Circle::new(c.clone(), r)),
            );
        } else {
            // A tracer or other point of one body: marked on its body's layer.
            let body = mech
                .bodies_of_point(p)
                .first()
                .copied()
                .unwrap_or(mech.ground);
            let name = &mech.bodies[body].name;
            add(
                &mut d,
                name,
                EntityType::Circle(Circle::new(c.clone(), 0.5 * r)),
            );
        }
        let t = Text {
            location: Point::new(c.x + 1.5 * r, c.y + 1.5 * r, 0.0),
            text_height: 1.5 * r,
            value: pt.name.clone(),
            ..Default::default()
        };
        add(&mut d, "labels", EntityType::Text(t));
    }
    for s in &mech.slides {
        let name = &mech.bodies[s.guide].name;
        add(
            &mut d,
            name,
            EntityType::Line(Line::new(at(s.on.0), at(s.on.1))),
        );
    }
    if let Driver::Distance { from, to } = mech.driver {
        add(
            &mut d,
            "actuator",
            EntityType::Line(Line::new(at(from), at(to))),
        );
    }
    let mut out = Vec::new();
    d.save(&mut out).expect("a drawing writes into memory");
    String::from_utf8_lossy(&out).into_owned()
}
