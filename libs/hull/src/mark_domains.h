#pragma once
// Private helper of libs/hull (not installed): nesting levels of the faces of a constrained
// (Delaunay) triangulation, as in CGAL's "triangulating a polygonal domain" example. The
// infinite face has level 0 and every crossing of a constraint adds one, so the faces of a
// polygon with holes (or an even-odd union of polygons) are those with an odd level.
// Requires a CDT whose face base carries `info().nesting` (an int, -1 = not yet visited), such
// as NestingCdt<Kernel>.
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <list>

namespace fvg::hull_detail {

struct NestingInfo {
  int nesting = -1;
};

// Constrained Delaunay triangulation over `Kernel` with an int per vertex (an index of the
// caller's) and a nesting level per face.
template <class Kernel>
using NestingCdt = CGAL::Constrained_Delaunay_triangulation_2<
    Kernel,
    CGAL::Triangulation_data_structure_2<
        CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>,
        CGAL::Constrained_triangulation_face_base_2<Kernel,
                                                    CGAL::Triangulation_face_base_with_info_2<NestingInfo, Kernel>>>,
    CGAL::Exact_predicates_tag>;

template <class CDT>
void MarkDomains(CDT& cdt, typename CDT::Face_handle start, int index, std::list<typename CDT::Edge>& border) {
  if (start->info().nesting != -1) return;
  std::list<typename CDT::Face_handle> queue{start};
  while (!queue.empty()) {
    typename CDT::Face_handle fh = queue.front();
    queue.pop_front();
    if (fh->info().nesting != -1) continue;
    fh->info().nesting = index;
    for (int i = 0; i < 3; ++i) {
      typename CDT::Edge e(fh, i);
      typename CDT::Face_handle nb = fh->neighbor(i);
      if (nb->info().nesting != -1) continue;
      if (cdt.is_constrained(e))
        border.push_back(e);
      else
        queue.push_back(nb);
    }
  }
}

// Sets info().nesting of every face (finite or not).
template <class CDT>
void MarkDomains(CDT& cdt) {
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info().nesting = -1;
  std::list<typename CDT::Edge> border;
  MarkDomains(cdt, cdt.infinite_face(), 0, border);
  while (!border.empty()) {
    typename CDT::Edge e = border.front();
    border.pop_front();
    typename CDT::Face_handle nb = e.first->neighbor(e.second);
    if (nb->info().nesting == -1) MarkDomains(cdt, nb, e.first->info().nesting + 1, border);
  }
}

}  // namespace fvg::hull_detail
