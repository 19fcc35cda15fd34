# alvinn_report: a DAgger run's report (report.md, the self-contained report.html, charts as
# PNG and SVG drawn by gnuplot). Uses drive (the run's summary, the subprocess runner).
add_library(alvinn_report STATIC dagger_report.cpp line_chart.cpp report_doc.cpp)
add_library(alvinn::report ALIAS alvinn_report)
alvinn_target_defaults(alvinn_report)
target_link_libraries(alvinn_report PUBLIC alvinn::common alvinn::drive)
