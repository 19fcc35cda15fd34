# alvinn_leaderboard: benchmark results files, ranking, Markdown and the self-contained
# HTML page (its HTML/CSS/JS compiled in from page_template.cpp).
add_library(alvinn_leaderboard STATIC
  board.cpp
  html.cpp
  markdown.cpp
  page_template.cpp
  results.cpp
)
add_library(alvinn::leaderboard ALIAS alvinn_leaderboard)
alvinn_target_defaults(alvinn_leaderboard)
target_link_libraries(alvinn_leaderboard
  PUBLIC alvinn::common alvinn::drive
  PRIVATE alvinn::nets nlohmann_json::nlohmann_json)
