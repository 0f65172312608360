//! Collider tags: who a collider belongs to, packed into rapier's `user_data` so contact
//! reports and the contact filter can name the link or object without a lookup table.

/// Owner of a collider.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColliderTag {
    /// The floor slab.
    Floor,
    /// Support surface `index` of the scene.
    Surface(u32),
    /// Labelled object `index` of the scene.
    Object(u32),
    /// A link of robot `robot`, on rigid body `part` of that robot.
    RobotLink {
        /// Robot index in the world.
        robot: u16,
        /// Part (rigid body) index in the robot.
        part: u16,
        /// URDF link index.
        link: u16,
    },
}

const KIND_SHIFT: u32 = 120;

impl ColliderTag {
    /// Packs the tag into a `u128` (kind in the top byte; 0 is never used, so a collider
    /// without a tag decodes to `None`).
    pub fn encode(self) -> u128 {
        match self {
            ColliderTag::Floor => 1u128 << KIND_SHIFT,
            ColliderTag::Surface(i) => (2u128 << KIND_SHIFT) | i as u128,
            ColliderTag::Object(i) => (3u128 << KIND_SHIFT) | i as u128,
            ColliderTag::RobotLink { robot, part, link } => {
                (4u128 << KIND_SHIFT)
                    | ((robot as u128) << 32)
                    | ((part as u128) << 16)
                    | link as u128
            }
        }
    }

    /// Unpacks a tag written by [`ColliderTag::encode`].
    pub fn decode(data: u128) -> Option<ColliderTag> {
        let low32 = (data & 0xffff_ffff) as u32;
        match data >> KIND_SHIFT {
            1 => Some(ColliderTag::Floor),
            2 => Some(ColliderTag::Surface(low32)),
            3 => Some(ColliderTag::Object(low32)),
            4 => Some(ColliderTag::RobotLink {
                robot: ((data >> 32) & 0xffff) as u16,
                part: ((data >> 16) & 0xffff) as u16,
                link: (data & 0xffff) as u16,
            }),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tags_round_trip() {
        for tag in [
            ColliderTag::Floor,
            ColliderTag::Surface(7),
            ColliderTag::Object(u32::MAX),
            ColliderTag::RobotLink {
                robot: 3,
                part: 65535,
                link: 12,
            },
        ] {
            assert_eq!(ColliderTag::decode(tag.encode()), Some(tag));
        }
        assert_eq!(ColliderTag::decode(0), None);
    }
}
