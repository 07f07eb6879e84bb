#pragma once
// A reconstruction that runs one iteration per Step() and shows its current surface as a
// snapshot (the sphere methods, fvg/methods/reconstructor.h): what the planner thread of
// fvg/pipeline/concurrent.h follows.
#include <memory>

#include "fvg/core/surface.h"

namespace fvg {

class SurfaceProducer {
 public:
  virtual ~SurfaceProducer() = default;
  virtual bool Done() const = 0;
  virtual void Step() = 0;
  virtual std::shared_ptr<const SurfaceSnapshot> Snapshot() const = 0;
};

}  // namespace fvg
