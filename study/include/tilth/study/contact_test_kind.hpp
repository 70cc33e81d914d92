#pragma once
// The three straw-soil contact-calibration tests (study/contact_calibration.hpp).

namespace tilth::study {

enum class contact_test { drop, tilt, rolling };

}  // namespace tilth::study
