#pragma once
// The published screening of Xu, Gou, Huang, Yu, Li & Wang, "Modeling and Parameter Selection
// of the Corn Straw-Soil Composite Model Based on the DEM", Agriculture 14(11) 2075 (2024),
// doi:10.3390/agriculture14112075: the critical loads of its Plackett-Burman runs (Table 3, in
// the run order of tilth's 20-run design, which is the study's) and the significance of each
// factor (Table 4). Run 9 is printed as 168.89 N in the paper; 148.89 N reproduces every figure
// of its Table 4 and is used here (docs/straw-model.md).
#include <array>

namespace tilth::study {

inline constexpr std::array<double, 20> screening_loads{157.49, 111.09, 166.17, 201.18, 152.05, 90.63,  53.57,
                                                        136.71, 148.89, 109.39, 128.32, 159.80, 102.93, 83.32,
                                                        90.12,  98.04,  127.08, 119.45, 125.26, 87.34};

struct screening_significance {
  const char* factor;
  double sum_of_squares, f_value, p_value;
};

/// Table 4, factors in the order A1 ... D3 (7 residual degrees of freedom).
inline constexpr std::array<screening_significance, 12> screening_anova{{
    {"A1", 1195.21, 6.54, 0.0377},
    {"B1", 848.77, 4.65, 0.0681},
    {"C1", 296.99, 1.63, 0.2431},
    {"D1", 0.0014, 7.91e-06, 0.9978},
    {"A2", 343.21, 1.88, 0.2129},
    {"B2", 0.4410, 0.0024, 0.9622},
    {"C2", 400.07, 2.19, 0.1826},
    {"D2", 649.69, 3.56, 0.1014},
    {"A3", 10777.33, 58.99, 0.0001},
    {"B3", 6739.22, 36.89, 0.0005},
    {"C3", 889.11, 4.87, 0.0632},
    {"D3", 7.78, 0.0426, 0.8424},
}};

inline constexpr double experimental_critical_load = 115.6;  ///< N, from Table 5's relative errors

}  // namespace tilth::study
