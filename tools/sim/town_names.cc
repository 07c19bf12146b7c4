#include "town_names.h"

namespace ella::sim::names {

const std::vector<std::string>& FirstNames() {
  static const std::vector<std::string> v{
      "Alice", "Bruno",  "Chiara", "Daniel", "Elizabeth", "Farid",   "Grace",  "Hiro",
      "Imani", "Jonas",  "Keiko",  "Liam",   "Maya",      "Nikolai", "Olivia", "Pedro",
      "Quinn", "Rosa",   "Samuel", "Tara",   "Umar",      "Vera",    "Wei",    "Ximena",
      "Yusuf", "Zoe",    "Amara",  "Ben",    "Carmen",    "Dev",     "Elena",  "Felix",
      "Gemma", "Hassan", "Ingrid", "Jamal",  "Kofi",      "Lena",    "Marco",  "Nora"};
  return v;
}
const std::vector<std::string>& LastNames() {
  static const std::vector<std::string> v{
      "Mensah",  "Rossi",  "Kowalski", "Okafor", "Tanaka", "Novak",  "Garcia",
      "Schmidt", "Haddad", "Larsen",   "Nguyen", "Patel",  "Murphy", "Silva",
      "Chen",    "Dubois", "Ivanova",  "Kim",    "Moreau", "Oduya",  "Petrov",
      "Quispe",  "Reyes",  "Sato",     "Turner", "Ueda",   "Varga",  "Walsh"};
  return v;
}
const std::vector<std::string>& StreetNames() {
  static const std::vector<std::string> v{
      "Maple",  "Harbor", "Elm",  "Station", "Mill",   "Church", "King",    "Queen",
      "Bridge", "Market", "Park", "Garden",  "River",  "Hill",   "Oak",     "Cedar",
      "Union",  "Canal",  "Lake", "Spring",  "Chapel", "Forge",  "Orchard", "Willow",
      "Ash",    "Birch",  "Pine", "Grove",   "Meadow", "Dock"};
  return v;
}
const std::vector<std::string>& Occupations() {
  static const std::vector<std::string> v{
      "teacher",    "nurse",        "software engineer", "chef",     "painter",
      "bus driver", "librarian",    "shop owner",        "student",  "retired carpenter",
      "journalist", "barista",      "architect",         "musician", "accountant",
      "gardener",   "photographer", "social worker",     "baker",    "mechanic"};
  return v;
}
const std::vector<std::string>& Values() {
  static const std::vector<std::string> v{"honesty and hard work",   "family above all",
                                          "creativity and freedom",  "helping neighbours",
                                          "learning every day",      "fairness and community",
                                          "health and balance",      "tradition and respect",
                                          "adventure and curiosity", "kindness to strangers"};
  return v;
}
const std::vector<std::string>& Hobbies() {
  static const std::vector<std::string> v{
      "chess",     "running",        "sketching",     "cooking",     "jazz",
      "gardening", "reading novels", "cycling",       "board games", "photography",
      "knitting",  "football",       "bird watching", "dancing",     "pottery"};
  return v;
}
const std::vector<std::string>& Lifestyles() {
  static const std::vector<std::string> v{
      "early riser, walks to work",       "night owl, works late",
      "busy with family in the evenings", "spends weekends outdoors",
      "likes quiet mornings in cafes",    "social, out most evenings",
      "keeps a strict routine",           "spontaneous, plans little"};
  return v;
}
const std::vector<std::string>& PlacePatterns(int place_type) {
  static const std::vector<std::vector<std::string>> v{
      {"{} Apartments", "{} House", "{} Residences", "{} Lofts", "{} Court"},
      {"{} Cinema", "{} Theatre", "{} Arcade", "{} Music Hall", "{} Bowling"},
      {"{} Diner", "{} Cafe", "{} Bakery", "{} Bistro", "{} Noodle Bar"},
      {"{} Offices", "{} Studio", "{} Tower", "{} Works", "{} Lab"},
      {"{} Market", "{} Grocery", "{} Hardware", "{} Books", "{} Florist"},
      {"{} Station", "{} Bus Stop", "{} Terminal"}};
  return v[place_type];
}
const std::vector<std::string>& PlaceWords() {
  static const std::vector<std::string> v{
      "Blue Fig",  "Golden Oak", "Corner", "Riverside", "Old Mill",   "Sunrise",
      "Northgate", "Lantern",    "Copper", "Juniper",   "Harbor",     "Maple",
      "Silver",    "Eastside",   "Willow", "Granite",   "Lighthouse", "Meadow",
      "Ember",     "Crescent",   "Union",  "Pioneer",   "Cobalt",     "Summit",
      "Orchard",   "Starling",   "Beacon", "Redwood",   "Saffron",    "Cedar"};
  return v;
}
const std::vector<std::string>& GroupNames() {
  static const std::vector<std::string> v{"Creative Minds Collective", "Green Thumb Society",
                                          "Neighbourhood Watch",       "Morning Runners Club",
                                          "Book Lovers Circle",        "Food Bank Volunteers",
                                          "Jazz Appreciation",         "Young Entrepreneurs",
                                          "Chess and Tea Club",        "Heritage Keepers"};
  return v;
}
const std::vector<std::string>& GroupPurposes() {
  static const std::vector<std::string> v{
      "bring art to everyday streets", "turn empty lots into gardens",
      "keep the blocks safe",          "run together before work",
      "share and discuss books",       "collect food for those in need",
      "organise small concerts",       "help each other start businesses",
      "play and teach chess",          "preserve the town's history"};
  return v;
}
const std::vector<CatalogueItem>& Catalogue() {
  static const std::vector<CatalogueItem> v{
      {"apple", 1},          {"bread", 3},     {"milk", 2},          {"cheese", 6},
      {"coffee beans", 9},   {"flowers", 12},  {"balloons", 5},      {"cake", 18},
      {"candles", 4},        {"notebook", 3},  {"paint brushes", 8}, {"canvas", 15},
      {"hammer", 14},        {"nails", 2},     {"rope", 7},          {"seeds", 3},
      {"watering can", 11},  {"lemonade", 2},  {"chess set", 25},    {"novel", 13},
      {"guitar strings", 9}, {"batteries", 5}, {"tea", 6},           {"cups", 4},
      {"napkins", 2},        {"lantern", 16},  {"map", 3},           {"soap", 2},
      {"blanket", 20},       {"sandwich", 5}};
  return v;
}
const std::vector<std::string>& ColourNames() {
  static const std::vector<std::string> v{"red",   "orange", "yellow",  "lime",
                                          "green", "teal",   "cyan",    "sky blue",
                                          "blue",  "violet", "magenta", "pink"};
  return v;
}

}  // namespace ella::sim::names
