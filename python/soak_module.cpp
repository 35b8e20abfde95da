// xgrasp.soak and xgrasp.process_usage (api/xgrasp/soak.h) for the Python module: the C++ API's
// soak loop with the GIL released, its reports as dicts.
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "xgrasp/soak.h"

namespace py = pybind11;

namespace {

py::dict report_dict(const xgrasp::SoakReport& r) {
  py::dict d;
  d["elapsed_s"] = r.elapsed_s;
  d["predictions"] = r.predictions;
  d["resident_mb"] = r.resident_mb;
  d["open_files"] = r.open_files;
  d["p50_ms"] = r.p50_ms;
  d["p90_ms"] = r.p90_ms;
  d["p99_ms"] = r.p99_ms;
  d["p999_ms"] = r.p999_ms;
  d["max_ms"] = r.max_ms;
  d["warm"] = r.warm;
  return d;
}

}  // namespace

void bind_soak(py::module_& m) {
  m.def(
      "process_usage",
      [] {
        const xgrasp::ProcessUsage u = xgrasp::process_usage();
        py::dict d;
        d["resident_mb"] = u.resident_mb;
        d["open_files"] = u.open_files;
        return d;
      },
      "This process's resident memory (MiB) and open file descriptors: {resident_mb, open_files}.");
  m.def(
      "soak",
      [](double minutes, double warmup_minutes, double report_s,
         const std::vector<std::string>& grippers, int scenes, const std::string& method,
         const std::string& model_dir, const py::object& on_report) {
        xgrasp::SoakOptions o;
        o.minutes = minutes;
        o.warmup_minutes = warmup_minutes;
        o.report_s = report_s;
        o.grippers = grippers;
        o.scenes = scenes;
        o.method = method;
        o.model_dir = model_dir;
        if (!on_report.is_none())
          o.on_report = [on_report](const xgrasp::SoakReport& r) {
            py::gil_scoped_acquire gil;
            on_report(report_dict(r));
          };
        xgrasp::SoakResult res;
        {
          py::gil_scoped_release nogil;
          res = xgrasp::soak(o);
        }
        py::list reports;
        for (const auto& r : res.reports) reports.append(report_dict(r));
        py::dict d;
        d["reports"] = reports;
        d["predictions_after_warmup"] = res.predictions_after_warmup;
        d["resident_start_mb"] = res.resident_start_mb;
        d["resident_end_mb"] = res.resident_end_mb;
        d["resident_growth_mb_per_10k"] = res.resident_growth_mb_per_10k;
        d["open_files_start"] = res.open_files_start;
        d["open_files_end"] = res.open_files_end;
        d["median_ms"] = res.median_ms;
        d["p99_ms"] = res.p99_ms;
        d["p999_ms"] = res.p999_ms;
        d["max_ms"] = res.max_ms;
        d["memory_ok"] = res.memory_ok;
        d["files_ok"] = res.files_ok;
        d["tail_ok"] = res.tail_ok;
        d["ok"] = res.ok();
        return d;
      },
      py::arg("minutes") = 1.0, py::arg("warmup_minutes") = -1.0, py::arg("report_s") = 60.0,
      py::arg("grippers") = std::vector<std::string>{"wsg50", "robotiq_3f", "delto_dg4f"},
      py::arg("scenes") = 8, py::arg("method") = "search", py::arg("model_dir") = "",
      py::arg("on_report") = py::none(),
      "The C++ API's soak (xgrasp/soak.h) with the GIL released: predictions in a loop over "
      "synthetic scenes and grippers for `minutes`, on_report(dict) after every report_s seconds; "
      "returns the reports and the verdict after the warm-up (resident growth <= 2 MB per 10 000 "
      "predictions, no growth in open files, p99.9 <= 3 x the median).");
}
