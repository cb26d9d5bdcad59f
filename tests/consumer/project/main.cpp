#include <pdm/pdm.hpp>
#include <iostream>
int main() {
  pdm::PointList<2> q = {{0.25, 0.25}, {0.75, 0.3}, {0.5, 0.8}};
  pdm::PowerDiagram<2> pd(pdm::Box<2>(), q);
  double total = 0;
  for (pdm::Index i = 0; i < pd.size(); ++i) total += pd.volume(i);
  std::cout << "total volume " << total << "\n";
}
