#pragma once
// The keyword arguments of qocsim.render and qocsim.compare: the video field list, documented by
// qocsim._qocsim (no GL loaded) and applied by qocsim._render.
#include "python/kwargs.h"
#include "viz/video_options.h"

namespace qocsim::python {

inline KwargsBinder VideoBinder(viz::VideoOptions& v) {
  KwargsBinder b;
  viz::Fields(b, v);
  return b;
}

}  // namespace qocsim::python
