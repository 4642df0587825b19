//! The goal vocabulary: which categories a detector looks for, and the role each plays in the
//! goal (target object, start receptacle, goal receptacle, other receptacle).

use aprr_types::{Goal, ObjectCategory, ReceptacleCategory};

/// A detectable category.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Category {
    /// A small object category.
    Object(ObjectCategory),
    /// A receptacle category.
    Receptacle(ReceptacleCategory),
}

impl Category {
    /// OVMM name.
    pub fn name(self) -> &'static str {
        match self {
            Category::Object(c) => c.name(),
            Category::Receptacle(c) => c.name(),
        }
    }
}

/// The role of a category in the episode's goal (the semantic map's channels, TASK.md section 5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum GoalRole {
    /// The object to find.
    Object,
    /// The receptacle it lies on.
    StartReceptacle,
    /// The receptacle it goes to.
    GoalReceptacle,
    /// Any other receptacle.
    Other,
}

/// The categories to detect for one goal: the target object, then every receptacle category (the
/// start and goal receptacles first), as OVMM's detectors are prompted.
#[derive(Clone, Debug, PartialEq)]
pub struct Vocabulary {
    /// The goal.
    pub goal: Goal,
    /// The categories, target object first.
    pub categories: Vec<Category>,
}

impl Vocabulary {
    /// The vocabulary of `goal`.
    pub fn for_goal(goal: Goal) -> Self {
        let mut categories = vec![
            Category::Object(goal.object),
            Category::Receptacle(goal.start_receptacle),
            Category::Receptacle(goal.goal_receptacle),
        ];
        categories.extend(
            ReceptacleCategory::all()
                .filter(|&c| c != goal.start_receptacle && c != goal.goal_receptacle)
                .map(Category::Receptacle),
        );
        Self { goal, categories }
    }

    /// Whether `c` is looked for.
    pub fn contains(&self, c: Category) -> bool {
        self.categories.contains(&c)
    }

    /// The goal role of `c` (receptacles not in the goal are `Other`), `None` for other objects.
    pub fn role(&self, c: Category) -> Option<GoalRole> {
        match c {
            Category::Object(o) if o == self.goal.object => Some(GoalRole::Object),
            Category::Object(_) => None,
            Category::Receptacle(r) if r == self.goal.start_receptacle => {
                Some(GoalRole::StartReceptacle)
            }
            Category::Receptacle(r) if r == self.goal.goal_receptacle => {
                Some(GoalRole::GoalReceptacle)
            }
            Category::Receptacle(_) => Some(GoalRole::Other),
        }
    }
}
