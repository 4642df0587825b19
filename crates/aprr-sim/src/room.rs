//! Rooms and doors of a home.

use crate::shape::Rect;

/// Room types of the built-in homes (TASK.md section 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RoomKind {
    /// Living room.
    Living,
    /// Kitchen.
    Kitchen,
    /// Dining room.
    Dining,
    /// Bedroom.
    Bedroom,
    /// Bathroom.
    Bathroom,
    /// Office.
    Office,
    /// Hallway.
    Hallway,
}

impl RoomKind {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            RoomKind::Living => "living",
            RoomKind::Kitchen => "kitchen",
            RoomKind::Dining => "dining",
            RoomKind::Bedroom => "bedroom",
            RoomKind::Bathroom => "bathroom",
            RoomKind::Office => "office",
            RoomKind::Hallway => "hallway",
        }
    }
}

/// One room: its type and its rectangle between wall centre lines (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Room {
    /// Room type.
    pub kind: RoomKind,
    /// Rectangle between wall centre lines (m).
    pub rect: Rect,
}

impl Room {
    /// The free interior, inside the walls' half thickness (m).
    pub fn interior(&self, wall_thickness: f32) -> Rect {
        self.rect.grown(-0.5 * wall_thickness)
    }
}

/// A door: an opening in the wall between two rooms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Door {
    /// The two rooms it connects (indices into the home's rooms).
    pub rooms: (usize, usize),
    /// Whether the wall it is in runs along y (a wall at constant x).
    pub along_y: bool,
    /// The wall line's constant coordinate (x when `along_y`, else y), m.
    pub line: f32,
    /// Start and end of the opening along the wall, m (width 0.9-1.2 m, TASK.md section 3).
    pub span: (f32, f32),
}

impl Door {
    /// Opening width (m).
    pub fn width(&self) -> f32 {
        self.span.1 - self.span.0
    }

    /// A rectangle in front of and behind the door, `depth` metres into both rooms and `margin`
    /// metres wider than the opening on both sides: furniture stays out of it.
    pub fn keep_out(&self, depth: f32, margin: f32) -> Rect {
        let (a, b) = (self.span.0 - margin, self.span.1 + margin);
        if self.along_y {
            Rect::new(
                glam::Vec2::new(self.line - depth, a),
                glam::Vec2::new(self.line + depth, b),
            )
        } else {
            Rect::new(
                glam::Vec2::new(a, self.line - depth),
                glam::Vec2::new(b, self.line + depth),
            )
        }
    }
}
