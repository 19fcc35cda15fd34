#pragma once
// The leaderboard page's HTML, CSS and JavaScript, compiled into the program (no network,
// no CDN). The JavaScript draws everything from the JSON embedded in the page.

namespace alvinn::tools::leaderboard {

// The page up to the embedded data (a <script type="application/json"> is opened at its end).
extern const char* const kPageHead;
// The rest of the page after the data (closes that script, then the page's own script).
extern const char* const kPageTail;

}  // namespace alvinn::tools::leaderboard
