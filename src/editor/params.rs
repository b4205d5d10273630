//! Parameter widgets built from a kind's [`ParamSpec`]s: sliders over the declared range
//! (so out-of-range values cannot be entered), combo boxes for choices, checkboxes,
//! colour pickers for colours, the parameter's doc as a tooltip. Right-click on a
//! widget, or Backspace with the pointer over it (Blender's habits), resets the
//! parameter to its default; a value typed into a slider's field applies once, on
//! Enter or when the field is left (one undo step, not one per keystroke).

use egui::PointerButton;

use crate::graph::{default_value, ParamSpec, ParamType, Value};

/// A change made through a widget.
pub struct ParamChange {
    /// The parameter.
    pub param: &'static str,
    /// Its new value (inside the declared range).
    pub value: Value,
    /// The widget is being dragged: the change merges with the drag's previous ones.
    pub dragging: bool,
}

/// Whether a `Vec3` parameter is a colour (shown with a colour picker).
pub fn is_colour(spec: &ParamSpec) -> bool {
    matches!(spec.ty, ParamType::Vec3 { min, .. } if min >= 0.0)
        && (spec.name.contains("color") || spec.doc.contains("colour"))
}

/// What the parameter rows did this frame.
#[derive(Default)]
pub struct ParamsOutput {
    /// The change made, if any.
    pub change: Option<ParamChange>,
    /// A drag ended (the caller closes the undo step).
    pub drag_ended: bool,
    /// The file button of this `Path` parameter was clicked (the caller opens its file
    /// browser).
    pub browse: Option<&'static str>,
}

/// One row per parameter: name, widget, and a file button for paths.
pub fn show(
    ui: &mut egui::Ui,
    specs: &'static [ParamSpec],
    value_of: impl Fn(&str) -> Value,
) -> ParamsOutput {
    let mut out = ParamsOutput::default();
    egui::Grid::new("params")
        .num_columns(3)
        .striped(true)
        .show(ui, |ui| {
            for spec in specs {
                let tooltip = format!("{}\n\n{}", spec.doc, spec.ty.describe());
                ui.label(spec.name).on_hover_text(&tooltip);
                let value = value_of(spec.name);
                let (new, response) = widget(ui, spec, &value);
                let response = response.on_hover_text(&tooltip);
                if response.drag_stopped() {
                    out.drag_ended = true;
                }
                let reset = reset_asked(ui, &response);
                let (new, dragging) = match reset {
                    true => (Some(default_value(&spec.ty)), false),
                    false => (new, response.dragged()),
                };
                if let Some(new) = new.filter(|new| *new != value) {
                    out.change = Some(ParamChange {
                        param: spec.name,
                        value: new,
                        dragging,
                    });
                }
                if matches!(spec.ty, ParamType::Path)
                    && ui
                        .button("…")
                        .on_hover_text("choose a file (stored relative to the graph)")
                        .clicked()
                {
                    out.browse = Some(spec.name);
                }
                ui.end_row();
            }
        });
    out
}

/// Whether the user asks to reset the widget of `response` to the default: the right
/// button is on it (egui's slider would otherwise jump to where it was pressed, so every
/// frame of the press resets), or Backspace is pressed with the pointer over it and no
/// text field being typed in (the key is consumed: it does not also delete the node).
fn reset_asked(ui: &egui::Ui, response: &egui::Response) -> bool {
    let right = ui.input(|i| {
        i.pointer.button_down(PointerButton::Secondary)
            || i.pointer.button_released(PointerButton::Secondary)
    });
    if right && (response.contains_pointer() || response.is_pointer_button_down_on()) {
        return true;
    }
    response.hovered()
        && !ui.ctx().egui_wants_keyboard_input()
        && ui.input_mut(|i| i.consume_key(egui::Modifiers::NONE, egui::Key::Backspace))
}

fn widget(ui: &mut egui::Ui, spec: &ParamSpec, value: &Value) -> (Option<Value>, egui::Response) {
    match (&spec.ty, value) {
        (
            ParamType::Float {
                min,
                max,
                min_exclusive,
                ..
            },
            Value::Float(x),
        ) => {
            let mut x = *x;
            let low = if *min_exclusive { next_up(*min) } else { *min };
            let r = ui.add(slider(egui::Slider::new(&mut x, low..=*max)));
            (r.changed().then_some(Value::Float(x)), r)
        }
        (ParamType::Int { min, max, .. }, Value::Int(i)) => {
            let mut i = *i;
            let r = ui.add(slider(egui::Slider::new(&mut i, *min..=*max)));
            (r.changed().then_some(Value::Int(i)), r)
        }
        (ParamType::Bool { .. }, Value::Bool(b)) => {
            let mut b = *b;
            let r = ui.checkbox(&mut b, "");
            (r.changed().then_some(Value::Bool(b)), r)
        }
        (ParamType::Choice { options, .. }, Value::Choice(c)) => {
            let mut picked = None;
            let r = egui::ComboBox::from_id_salt(spec.name)
                .selected_text(*c)
                .show_ui(ui, |ui| {
                    for option in options.iter() {
                        if ui.selectable_label(option == c, *option).clicked() {
                            picked = Some(Value::Choice(option));
                        }
                    }
                })
                .response;
            (picked, r)
        }
        (ParamType::Vec3 { min, max, .. }, Value::Vec3(v)) => {
            let mut v = *v;
            let inner = ui.horizontal(|ui| {
                let mut changed = false;
                let mut response: Option<egui::Response> = None;
                if is_colour(spec) {
                    let mut c = v.map(|x| x.clamp(0.0, 1.0));
                    let r = ui.color_edit_button_rgb(&mut c);
                    if r.changed() {
                        v = c;
                        changed = true;
                    }
                    response = Some(r);
                }
                let speed = ((*max - *min) / 500.0).clamp(0.001, 1.0);
                for x in v.iter_mut() {
                    let r = ui.add(
                        egui::DragValue::new(x)
                            .range(*min..=*max)
                            .speed(speed)
                            .max_decimals(3),
                    );
                    changed |= r.changed();
                    response = Some(match response {
                        Some(prev) => prev.union(r),
                        None => r,
                    });
                }
                (changed, response.expect("three drag values"))
            });
            let (changed, r) = inner.inner;
            (changed.then_some(Value::Vec3(v)), r)
        }
        (ParamType::Path, Value::Path(p)) => {
            // The text being typed lives in egui's memory until the field is left: a
            // path applies then, not per keystroke.
            let id = ui.id().with(("path", spec.name));
            let mut text = ui
                .data(|d| d.get_temp::<String>(id))
                .unwrap_or_else(|| p.clone());
            let r = ui.text_edit_singleline(&mut text);
            if r.has_focus() {
                ui.data_mut(|d| d.insert_temp(id, text.clone()));
            }
            let commit = r.lost_focus() && text != *p;
            if r.lost_focus() {
                ui.data_mut(|d| d.remove::<String>(id));
            }
            (commit.then_some(Value::Path(text)), r)
        }
        _ => (None, ui.label(format!("{value:?}"))),
    }
}

/// A slider kept in its range whose typed value applies once, when the field is left.
fn slider(slider: egui::Slider<'_>) -> egui::Slider<'_> {
    slider
        .clamping(egui::SliderClamping::Always)
        .update_while_editing(false)
}

/// The smallest f32 above `x` (for ranges open at the bottom).
fn next_up(x: f32) -> f32 {
    if x == 0.0 {
        f32::MIN_POSITIVE
    } else {
        let bits = x.to_bits();
        f32::from_bits(if x > 0.0 { bits + 1 } else { bits - 1 })
    }
}
